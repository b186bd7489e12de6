// The CLI's MPI adapter: a sharded `graph build` under mpirun (issue: database scale). Core knows
// no MPI; this turns MPI_COMM_WORLD into core's ShardExchange (transitions.hpp). Without an MPI
// build (MOGRAPH_HAVE_MPI) or when not launched by mpirun, there is one process and no exchange.
#pragma once
#include <exception>
#include <memory>

#include "mograph/transitions.hpp"

namespace mograph::cli {

class MpiJob {
public:
    // Initialises MPI only when this process was started by an MPI launcher (its environment
    // says so), so the plain CLI never pays for MPI_Init.
    MpiJob(int* argc, char*** argv);
    ~MpiJob();
    MpiJob(const MpiJob&) = delete;
    MpiJob& operator=(const MpiJob&) = delete;

    bool active() const { return size_ > 1 || launched_; }  // under mpirun (even -np 1)
    int rank() const { return rank_; }
    int size() const { return size_; }
    bool exchanged() const { return exchanged_; }  // a collective call has started
    // The exchange of this job (null without MPI). Once used, a failure on one rank aborts the
    // job (fail()), because the others would wait for it for ever.
    // `threads` > 0 sets this process's grid workers (without MPI too: then one shard, itself).
    const ShardExchange* exchange(int threads = 0);
    // Collective, before the build's first exchange: each rank says whether it read its inputs
    // (`own` is its failure, or null). When any did not, the job ends cleanly on every rank
    // instead of rank 0 waiting for ever in that exchange: rank 0 throws an InputError naming
    // each failed rank and its error (or its own exception when every rank failed alike), the
    // others an InputError main does not print. Without mpirun: rethrows `own`.
    void check_loaded(std::exception_ptr own);
    // Called by main on an error: ends the job cleanly when no collective call has started yet
    // (every rank read the same inputs and fails alike), aborts it otherwise.
    [[noreturn]] void fail(int code);

private:
    bool launched_ = false, exchanged_ = false;
    int rank_ = 0, size_ = 1;
    std::unique_ptr<ShardExchange> exchange_;
};

// The job of this process (set by main).
MpiJob& mpi_job();

// This process's peak resident memory so far, in MB (getrusage).
double peak_rss_mb();

}  // namespace mograph::cli
