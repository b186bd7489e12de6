// Distance-grid benchmark (plain program; prints figures and ratios, asserts nothing):
//  1. our grid's GFLOP/s against Eigen float GEMMs of the same shapes, same thread count, same run;
//  2. speed-up over the per-pair reference loop (timed on a sample of pairs, extrapolated);
//  3. a scale sweep of the whole transition search on the built-in walker (each size in a child
//     process, so its peak memory is its own).
// Usage: bench_grid [largest N (default 50000)] [threads (default 2)]
#include <Eigen/Core>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <sys/resource.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>
#include <vector>

#include "mograph/distance_grid.hpp"
#include "mograph/point_clouds.hpp"
#include "mograph/synthetic.hpp"
#include "mograph/transitions.hpp"

using namespace mograph;
using Clock = std::chrono::steady_clock;
using RowMat = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

namespace {

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

double cpu_seconds() {  // user + system time of this process (the machine may be shared)
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    return ru.ru_utime.tv_sec + ru.ru_stime.tv_sec + 1e-6 * (ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
}

long vm_hwm_kb() {  // peak resident memory of this process
    std::ifstream in("/proc/self/status");
    std::string line;
    while (std::getline(in, line))
        if (line.rfind("VmHWM:", 0) == 0) return std::atol(line.c_str() + 6);
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    return ru.ru_maxrss;
}

PointClouds walker_points(int frames) {
    WalkerOptions o;
    o.seconds = (frames - 1) / o.fps;
    return motion_points(make_walker(o));
}

struct Timing {
    double wall = 1e300, cpu = 1e300;  // best of the repetitions
};

// Best wall and CPU time of `reps` runs of f (the machine may be shared: the best run is the one
// least disturbed, and CPU time does not count time spent waiting for a core).
template <class F>
Timing best_of(int reps, F&& f) {
    Timing t;
    for (int r = 0; r < reps; ++r) {
        const double c0 = cpu_seconds();
        const auto t0 = Clock::now();
        f();
        t.wall = std::min(t.wall, seconds_since(t0));
        t.cpu = std::min(t.cpu, cpu_seconds() - c0);
    }
    return t;
}

// Eigen GEMMs of the grid's tile shapes, n x 2P times 2P x n twice and depth P once (n = rows of a
// full tile's GEMMs),
// `reps` times on each of `threads` threads. Returns the flops done.
double eigen_gemms(int n, int P, int threads, int reps) {
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t)
        pool.emplace_back([&] {
            RowMat A = RowMat::Random(n, 2 * P), B = RowMat::Random(n, 2 * P), C = RowMat::Random(n, 2 * P);
            RowMat Ay = RowMat::Random(n, P), By = RowMat::Random(n, P);
            RowMat G(n, n), H(n, n), Y(n, n);
            for (int r = 0; r < reps; ++r) {
                G.noalias() = A * B.transpose();
                H.noalias() = A * C.transpose();
                Y.noalias() = Ay * By.transpose();
            }
            if (G(0, 0) + H(0, 0) + Y(0, 0) == 12345.f) std::printf(" ");  // keep the work
        });
    for (auto& th : pool) th.join();
    return double(threads) * reps * 2.0 * n * n * 5.0 * P;
}

void sweep_one(int frames, int threads) {
    const auto t0 = Clock::now();
    const PointClouds pc = walker_points(frames);
    const double t_walker = seconds_since(t0);
    TransitionOptions opt;
    opt.threads = threads;
    const double cpu0 = cpu_seconds();
    const TransitionSearch s = find_transitions({pc}, opt);
    const double cpu = cpu_seconds() - cpu0;
    std::printf("  N = %6d frames: %7.2f s wall (%7.2f s CPU, grid %6.2f s at %5.1f GFLOP/s), peak memory %6.1f MB, "
                "%lld pairs, %zu local minima, %zu selected (walker made in %.2f s)\n",
                frames, s.seconds, cpu, s.grid.seconds, s.grid.gemm_flops / s.grid.seconds / 1e9, vm_hwm_kb() / 1024.0,
                (long long)s.pairs, s.local_minima.size(), s.selected.size(), t_walker);
    std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
    const int largest = argc > 1 ? std::atoi(argv[1]) : 50000;
    const int threads = argc > 2 ? std::atoi(argv[2]) : 2;
    const int k = 10, tile = 256;
    std::printf("bench_grid: window %d, tile %d, %d threads, %u hardware threads\n", k, tile, threads,
                std::thread::hardware_concurrency());

    // 1. GEMM rate: our whole grid (GEMMs + window sums + centroid terms + Eq.1 residual) in GEMM
    //    flops per second, against Eigen doing only the GEMMs of the same shapes.
    const PointClouds pc = walker_points(4000);
    const int P = pc.points;
    for (int th : {1, threads}) {
        GridStats st;
        const Timing ours = best_of(3, [&] { st = for_each_grid_tile({pc}, k, tile, [](const GridTile&) {}, {}, 1, th); });
        // as many Eigen GEMMs as the grid has tiles, so both do the same flops
        const int reps = std::max(1, int(st.gemm_flops / eigen_gemms(st.gemm_rows, P, 1, 1) / th));
        double flops = 0;
        const Timing eig = best_of(3, [&] { flops = eigen_gemms(st.gemm_rows, P, th, reps); });
        if (th == 1) std::printf("[gemm] tile %d -> GEMMs of %d x %d x %d and %d x %d x %d\n", st.tile, st.gemm_rows, 2 * P,
                                 st.gemm_rows, st.gemm_rows, P, st.gemm_rows);
        std::printf("[gemm] %d thread(s): grid %.1f GFLOP/s wall, %.1f per CPU-second (%lld pairs in %.2f s); "
                    "Eigen GEMMs of the same shapes %.1f GFLOP/s wall, %.1f per CPU-second -> ratio %.0f%% (wall), "
                    "%.0f%% (CPU)\n",
                    th, st.gemm_flops / ours.wall / 1e9, st.gemm_flops / ours.cpu / 1e9, (long long)st.pairs, ours.wall,
                    flops / eig.wall / 1e9, flops / eig.cpu / 1e9, 100 * (st.gemm_flops / ours.wall) / (flops / eig.wall),
                    100 * (st.gemm_flops / ours.cpu) / (flops / eig.cpu));
    }

    // 2. Per-pair reference loop on a sample of pairs, extrapolated to the whole grid.
    {
        const int rows = pc.frames - k + 1;
        const int sample = 20000;
        double sink = 0;
        const Timing ref = best_of(1, [&] {
            for (int n = 0; n < sample; ++n) {
                const int i = int((n * 7919LL) % rows), j = k - 1 + int((n * 104729LL) % rows);
                sink += window_distance_reference(pc, i, pc, j, k);
            }
        });
        const double per_pair = ref.wall / sample;
        const double ref_total = per_pair * double(rows) * rows;
        const double ref_total_cpu = ref.cpu / sample * double(rows) * rows;
        const Timing g1 = best_of(2, [&] { for_each_grid_tile({pc}, k, tile, [](const GridTile&) {}, {}, 1, 1); });
        const Timing gn = best_of(2, [&] { for_each_grid_tile({pc}, k, tile, [](const GridTile&) {}, {}, 1, threads); });
        std::printf("[reference] %.2f us per pair -> %.1f s for the %d x %d grid (extrapolated from %d pairs; sum %.3g)\n",
                    per_pair * 1e6, ref_total, rows, rows, sample, sink);
        std::printf("[reference] grid %.2f s on 1 thread: %.0fx faster (%.0fx per CPU-second); %.2f s on %d threads: "
                    "%.0fx faster\n",
                    g1.wall, ref_total / g1.wall, ref_total_cpu / g1.cpu, gn.wall, threads, ref_total / gn.wall);
    }

    // 3. Scale sweep, each size in its own process.
    std::printf("[sweep] find_transitions on the walker (ratio 0.2), %d threads:\n", threads);
    std::fflush(stdout);
    for (int n : {1000, 5000, 20000, 50000}) {
        if (n > largest) break;
        const pid_t pid = fork();
        if (pid == 0) {
            sweep_one(n, threads);
            std::fflush(stdout);
            _exit(0);
        }
        int status = 0;
        waitpid(pid, &status, 0);
        if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) std::printf("  N = %d: child failed\n", n);
    }
    return 0;
}
