#include "mpi_exchange.hpp"

#include "mograph/error.hpp"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <thread>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>
#include <sched.h>
#include <sys/resource.h>
#include <sys/sysinfo.h>

#ifdef MOGRAPH_HAVE_MPI
#include <mpi.h>
#endif

namespace mograph::cli {

namespace {
MpiJob* g_job = nullptr;

// mpirun binds each rank to its share of the cores. Once rank 0 holds every rank's candidates,
// the others only wait (asleep, see ~MpiJob), so rank 0's later threads (refine, edges) may run
// on all of this node's cores. Threads started after this call inherit it; failure is harmless.
void widen_to_all_cores() {
    cpu_set_t all;
    CPU_ZERO(&all);
    for (int c = 0; c < get_nprocs() && c < CPU_SETSIZE; ++c) CPU_SET(c, &all);
    (void)sched_setaffinity(0, sizeof all, &all);
}

bool started_by_launcher() {
    for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK", "MPI_LOCALNRANKS"})
        if (std::getenv(v)) return true;
    return false;
}
}  // namespace

double peak_rss_mb() {
    struct rusage ru {};
    getrusage(RUSAGE_SELF, &ru);
    return double(ru.ru_maxrss) / 1024.0;  // kilobytes on Linux
}

MpiJob& mpi_job() {
    static MpiJob none(nullptr, nullptr);
    return g_job ? *g_job : none;
}

MpiJob::MpiJob(int* argc, char*** argv) {
#ifdef MOGRAPH_HAVE_MPI
    if (argc && started_by_launcher()) {
        MPI_Init(argc, argv);
        MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
        MPI_Comm_size(MPI_COMM_WORLD, &size_);
        launched_ = true;
    }
#else
    (void)argc;
    (void)argv;
#endif
    if (argc) g_job = this;
}

MpiJob::~MpiJob() {
#ifdef MOGRAPH_HAVE_MPI
    if (launched_) {
        // Ranks that finish early wait here for rank 0 asleep: Open MPI's blocking calls poll,
        // and a polling rank takes the core that rank 0's threads refine and build the graph on.
        MPI_Request done_all;
        MPI_Ibarrier(MPI_COMM_WORLD, &done_all);
        for (int done = 0;;) {
            MPI_Test(&done_all, &done, MPI_STATUS_IGNORE);
            if (done) break;
            std::this_thread::sleep_for(std::chrono::milliseconds(2));
        }
        MPI_Finalize();
    }
#endif
    if (g_job == this) g_job = nullptr;
}

const ShardExchange* MpiJob::exchange(int threads) {
    if (!launched_) {
        if (threads <= 0) return nullptr;
        exchange_ = std::make_unique<ShardExchange>();  // one process: its own shard
        exchange_->threads = threads;
        exchange_->sum = [](int64_t v) { return v; };
        exchange_->gather = [](const std::vector<char>& b) { return b; };
        return exchange_.get();
    }
#ifdef MOGRAPH_HAVE_MPI
    if (!exchange_) {
        exchange_ = std::make_unique<ShardExchange>();
        exchange_->shard = {rank_, size_};
        // Ranks on one node share its cores (Open MPI says how many ranks this node runs).
        const char* local = std::getenv("OMPI_COMM_WORLD_LOCAL_SIZE");
        const int on_node = local ? std::max(1, std::atoi(local)) : 1;
        exchange_->threads = std::max(1, int(std::thread::hardware_concurrency()) / on_node);
        exchange_->sum = [this](int64_t v) {
            exchanged_ = true;
            long long in = v, out = 0;
            MPI_Allreduce(&in, &out, 1, MPI_LONG_LONG, MPI_SUM, MPI_COMM_WORLD);
            return int64_t(out);
        };
        exchange_->gather = [this](const std::vector<char>& bytes) {
            exchanged_ = true;
            if (bytes.size() > size_t(1) << 30) throw std::runtime_error("sharded build: more than 1 GiB of candidates on one rank");
            int n = int(bytes.size());
            std::vector<int> counts(rank_ == 0 ? size_ : 0), offsets(counts.size());
            MPI_Gather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
            std::vector<char> all;
            if (rank_ == 0) {
                long long total = 0;
                for (int r = 0; r < size_; ++r) {
                    offsets[r] = int(total);
                    total += counts[r];
                }
                if (total > (1LL << 31) - 1) throw std::runtime_error("sharded build: more than 2 GiB of candidates in all");
                all.resize(size_t(total));
            }
            MPI_Gatherv(bytes.data(), n, MPI_CHAR, all.data(), counts.data(), offsets.data(), MPI_CHAR, 0, MPI_COMM_WORLD);
            if (rank_ == 0) widen_to_all_cores();
            return all;
        };
    }
    if (threads > 0) exchange_->threads = threads;
    return exchange_.get();
#else
    return nullptr;
#endif
}

void MpiJob::check_loaded(std::exception_ptr own) {
    if (!launched_) {
        if (own) std::rethrow_exception(own);
        return;
    }
#ifdef MOGRAPH_HAVE_MPI
    std::string error;
    if (own) try {
            std::rethrow_exception(own);
        } catch (const std::exception& e) {
            error = e.what();
        }
    int mine = own ? 1 : 0, failed = 0;
    MPI_Allreduce(&mine, &failed, 1, MPI_INT, MPI_SUM, MPI_COMM_WORLD);
    if (failed == 0) return;
    // Every rank's message to rank 0 (one collective each way: every rank takes part).
    int n = int(std::min<size_t>(error.size(), 4096));
    std::vector<int> counts(static_cast<size_t>(size_)), offsets(counts.size());
    MPI_Gather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
    std::vector<char> all;
    if (rank_ == 0) {
        for (int r = 0, at = 0; r < size_; at += counts[size_t(r)], ++r) offsets[size_t(r)] = at;
        all.resize(size_t(offsets.back() + counts.back()));
    }
    MPI_Gatherv(error.data(), n, MPI_CHAR, all.data(), counts.data(), offsets.data(), MPI_CHAR, 0, MPI_COMM_WORLD);
    if (rank_ != 0) throw InputError(error.empty() ? "another rank could not read its inputs" : error);
    bool alike = failed == size_;
    std::string report;
    for (int r = 0; r < size_; ++r) {
        const std::string msg(all.data() + offsets[size_t(r)], size_t(counts[size_t(r)]));
        alike = alike && msg == error;
        if (counts[size_t(r)] > 0) report += "; rank " + std::to_string(r) + ": " + msg;
    }
    if (alike) std::rethrow_exception(own);  // the same bad input everywhere: say it once, as one process
    throw InputError("the inputs could not be read on " + std::to_string(failed) + " of " + std::to_string(size_) +
                     " ranks" + report);
#endif
}

void MpiJob::fail(int code) {
#ifdef MOGRAPH_HAVE_MPI
    if (launched_ && exchanged_) MPI_Abort(MPI_COMM_WORLD, code);
    if (launched_) MPI_Finalize();
    launched_ = false;
#endif
    std::exit(code);
}

}  // namespace mograph::cli
