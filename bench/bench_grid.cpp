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

// Eigen GEMMs of the grid's tile shapes: (T+k-1) x 2P times 2P x (T+k-1), twice, and depth P once,
// repeated `reps` times on each of `threads` threads. Returns GFLOP/s.
double eigen_gemm_rate(int tile, int k, int P, int threads, double seconds_target) {
    const int n = tile + k - 1;
    auto run = [&](int reps, double& flops) {
        flops = 0;
        std::vector<std::thread> pool;
        for (int t = 0; t < threads; ++t)
            pool.emplace_back([&, t] {
                (void)t;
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
        flops = double(threads) * reps * 2.0 * n * n * 5.0 * P;
    };
    double flops;
    auto t0 = Clock::now();
    run(5, flops);
    const double per_rep = seconds_since(t0) / 5;
    const int reps = std::max(5, int(seconds_target / per_rep));
    t0 = Clock::now();
    run(reps, flops);
    return flops / seconds_since(t0) / 1e9;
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
        const double eig = eigen_gemm_rate(tile, k, P, th, 1.5);
        const GridStats st = for_each_grid_tile({pc}, k, tile, [](const GridTile&) {}, {}, 1, th);
        const double ours = st.gemm_flops / st.seconds / 1e9;
        std::printf("[gemm] %d thread(s): grid %.1f GFLOP/s (%.2f s for %lld pairs, %.0f%% of it inside GEMMs), "
                    "Eigen GEMM same shapes %.1f GFLOP/s -> ratio %.0f%%\n",
                    th, ours, st.seconds, (long long)st.pairs, 100 * st.gemm_seconds / th / st.seconds, eig,
                    100 * ours / eig);
    }

    // 2. Per-pair reference loop on a sample of pairs, extrapolated to the whole grid.
    {
        const int rows = pc.frames - k + 1;
        const int sample = 20000;
        const auto t0 = Clock::now();
        double sink = 0;
        for (int n = 0; n < sample; ++n) {
            const int i = int((n * 7919LL) % rows), j = k - 1 + int((n * 104729LL) % rows);
            sink += window_distance_reference(pc, i, pc, j, k);
        }
        const double per_pair = seconds_since(t0) / sample;
        const double ref_total = per_pair * double(rows) * rows;
        const GridStats st1 = for_each_grid_tile({pc}, k, tile, [](const GridTile&) {}, {}, 1, 1);
        const GridStats stn = for_each_grid_tile({pc}, k, tile, [](const GridTile&) {}, {}, 1, threads);
        std::printf("[reference] %.2f us per pair -> %.1f s for the %d x %d grid (extrapolated from %d pairs; sum %.3g)\n",
                    per_pair * 1e6, ref_total, rows, rows, sample, sink);
        std::printf("[reference] grid %.2f s on 1 thread: %.0fx faster; %.2f s on %d threads: %.0fx faster\n", st1.seconds,
                    ref_total / st1.seconds, stn.seconds, threads, ref_total / stn.seconds);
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
