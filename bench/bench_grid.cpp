// Distance-grid benchmark (plain program; prints figures and ratios, asserts nothing):
//  1. the machine's peak: Eigen's float GEMM (2048^3) built with -march=native (native_peak.cpp),
//     on 1 and on N threads;
//  2. each grid kernel variant this CPU runs (SSE2, AVX2, AVX-512): the grid of a 4000-frame
//     walker, its products' rate and the whole grid's, as a fraction of that peak;
//  3. our grid against Eigen GEMMs of the same shapes built like the core (same run, same threads);
//  4. speed-up over the per-pair reference loop (timed on a sample of pairs, extrapolated);
//  5. the whole transition search on the walker at growing sizes, each in a child process (so its
//     peak memory is its own), on N threads, and the largest also on 1 thread.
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

#include "../core/src/grid_kernel.hpp"
#include "mograph/distance_grid.hpp"
#include "mograph/point_clouds.hpp"
#include "mograph/synthetic.hpp"
#include "mograph/transitions.hpp"

double native_sgemm_seconds(int n, int reps, float* sink);  // native_peak.cpp
const char* native_simd();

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

// f(thread) on `threads` threads at once.
template <class F>
void on_threads(int threads, F&& f) {
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t) pool.emplace_back([&f, t] { f(t); });
    for (auto& th : pool) th.join();
}

// GFLOP/s of the -march=native Eigen GEMM, 2048^3 on each of `threads` threads at once (each
// thread's best product; they run side by side).
double native_peak(int threads) {
    const int n = 2048;
    std::vector<double> best(static_cast<size_t>(threads));
    std::vector<float> sink(static_cast<size_t>(threads));
    on_threads(threads, [&](int t) { best[size_t(t)] = native_sgemm_seconds(n, 5, &sink[size_t(t)]); });
    double gflops = 0;
    for (double b : best) gflops += 2.0 * n * n * n / b / 1e9;
    if (sink[0] == 12345.f) std::printf(" ");
    return gflops;
}

// Eigen GEMMs of the grid's tile shapes as the core builds them (n x 2P times 2P x n twice and
// depth P once), `reps` times on each of `threads` threads. Returns the flops done.
double eigen_gemms(int n, int P, int threads, int reps) {
    on_threads(threads, [&](int) {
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
    return double(threads) * reps * 2.0 * n * n * 5.0 * P;
}

// 2. Every variant on the same grid, 1 and N threads.
void variants(const PointClouds& pc, int k, int tile, int threads, const double peak[2]) {
    int n = 0;
    const gridk::Kernel* const* all = gridk::compiled_kernels(&n);
    for (int v = 0; v < n; ++v) {
        if (!gridk::cpu_runs(*all[v])) continue;
        setenv("MOGRAPH_SIMD", all[v]->name, 1);
        for (int ti = 0; ti < 2; ++ti) {
            const int th = ti == 0 ? 1 : threads;
            GridStats st;
            const Timing t = best_of(3, [&] { st = for_each_grid_tile({pc}, k, tile, {}, {}, 1, th); });
            const double products = st.gemm_flops / st.gemm_seconds * th / 1e9, whole = st.gemm_flops / t.wall / 1e9;
            std::printf("[kernel] %-6s %d thread(s): grid %.3f s; products %.1f GFLOP/s (%.0f%% of the native peak), "
                        "whole grid %.1f GFLOP/s (%.0f%%), %.2f G window pairs/s\n",
                        st.kernel, th, t.wall, products, 100 * products / peak[ti], whole, 100 * whole / peak[ti],
                        double(st.pairs) / t.wall / 1e9);
        }
    }
    unsetenv("MOGRAPH_SIMD");
}

// 3. Our grid (products + window sums + centroid terms + Eq.1 residual, upper half only) against
//    Eigen doing only the GEMMs of the same shapes for every tile of the whole grid.
void against_eigen(const PointClouds& pc, int k, int tile, int threads) {
    const int P = pc.points;
    for (int th : {1, threads}) {
        GridStats st;
        const Timing ours = best_of(3, [&] { st = for_each_grid_tile({pc}, k, tile, {}, {}, 1, th); });
        const int tiles = int(2 * st.tasks - (pc.frames - k + st.tile) / st.tile);  // upper + mirrored
        const int reps = std::max(1, tiles / th);
        double flops = 0;
        const Timing eig = best_of(3, [&] { flops = eigen_gemms(st.gemm_rows, P, th, reps); });
        std::printf("[eigen] %d thread(s): our grid %.3f s (%s); Eigen GEMMs (baseline build) for its %d tiles "
                    "(%d x %d x %d, ...) %.3f s -> ours %.2fx faster\n",
                    th, ours.wall, st.kernel, tiles, st.gemm_rows, 2 * P, st.gemm_rows, eig.wall * tiles / (reps * th),
                    eig.wall * tiles / (reps * th) / ours.wall);
        (void)flops;
    }
}

// 4. Per-pair reference loop on a sample of pairs, extrapolated to the whole grid.
void against_reference(const PointClouds& pc, int k, int tile, int threads) {
    const int rows = pc.frames - k + 1;
    const int sample = 20000;
    double sink = 0;
    const Timing ref = best_of(1, [&] {
        for (int n = 0; n < sample; ++n) {
            const int i = int((n * 7919LL) % rows), j = k - 1 + int((n * 104729LL) % rows);
            sink += window_distance_reference(pc, i, pc, j, k);
        }
    });
    const double ref_total = ref.wall / sample * double(rows) * rows;
    const Timing g1 = best_of(2, [&] { for_each_grid_tile({pc}, k, tile, {}, {}, 1, 1); });
    const Timing gn = best_of(2, [&] { for_each_grid_tile({pc}, k, tile, {}, {}, 1, threads); });
    std::printf("[reference] %.2f us per pair -> %.1f s for the %d x %d grid (extrapolated from %d pairs; sum %.3g)\n",
                ref.wall / sample * 1e6, ref_total, rows, rows, sample, sink);
    std::printf("[reference] grid %.3f s on 1 thread: %.0fx faster; %.3f s on %d threads: %.0fx faster\n", g1.wall,
                ref_total / g1.wall, gn.wall, threads, ref_total / gn.wall);
}

struct SweepResult {
    double wall = 0, grid = 0, flops = 0, peak_mb = 0;
};

// One find_transitions in a child process; its figures come back through a pipe.
SweepResult sweep_one(int frames, int threads, double peak) {
    int fd[2];
    if (pipe(fd) != 0) return {};
    const pid_t pid = fork();
    if (pid == 0) {
        close(fd[0]);
        const PointClouds pc = walker_points(frames);
        TransitionOptions opt;
        opt.threads = threads;
        const double cpu0 = cpu_seconds();
        const TransitionSearch s = find_transitions({pc}, opt);
        const double cpu = cpu_seconds() - cpu0;
        const SweepResult r{s.seconds, s.grid.seconds, s.grid.gemm_flops, vm_hwm_kb() / 1024.0};
        std::printf("  N = %6d, %d thread(s): %6.2f s wall (%6.2f s CPU; grid %6.2f s, %5.1f GFLOP/s = %.0f%% of the "
                    "native peak; %s), peak memory %6.1f MB, %lld pairs, %lld local minima, %zu selected%s\n",
                    frames, threads, s.seconds, cpu, s.grid.seconds, s.grid.gemm_flops / s.grid.seconds / 1e9,
                    100 * s.grid.gemm_flops / s.grid.seconds / 1e9 / peak, s.grid.kernel, r.peak_mb,
                    (long long)s.pairs, (long long)s.minima, s.selected.size(), s.grid_passes > 1 ? " (2 passes)" : "");
        std::fflush(stdout);
        if (write(fd[1], &r, sizeof r) != ssize_t(sizeof r)) _exit(1);
        _exit(0);
    }
    close(fd[1]);
    SweepResult r;
    if (read(fd[0], &r, sizeof r) != ssize_t(sizeof r)) std::printf("  N = %d: child failed\n", frames);
    close(fd[0]);
    int status = 0;
    waitpid(pid, &status, 0);
    return r;
}

}  // namespace

int main(int argc, char** argv) {
    const int largest = argc > 1 ? std::atoi(argv[1]) : 50000;
    const int threads = argc > 2 ? std::atoi(argv[2]) : 2;
    const int k = 10, tile = 256;
    std::printf("bench_grid: window %d, tile %d, %d threads, %u hardware threads, kernel %s unless forced\n", k, tile,
                threads, std::thread::hardware_concurrency(), gridk::select_kernel().name);
    const double peak[2] = {native_peak(1), native_peak(threads)};
    std::printf("[peak] Eigen float GEMM 2048^3 built with -march=native (%s): %.1f GFLOP/s on 1 thread, %.1f on %d\n",
                native_simd(), peak[0], peak[1], threads);
    std::fflush(stdout);

    const PointClouds pc = walker_points(4000);
    variants(pc, k, tile, threads, peak);
    against_eigen(pc, k, tile, threads);
    against_reference(pc, k, tile, threads);

    std::printf("[sweep] find_transitions on the walker (ratio 0.2):\n");
    std::fflush(stdout);
    SweepResult last;
    int n_last = 0;
    for (int n : {1000, 5000, 20000, 50000, 100000}) {
        if (n > largest) break;
        last = sweep_one(n, threads, peak[1]);
        n_last = n;
    }
    if (n_last > 0 && threads > 1) {
        const SweepResult one = sweep_one(n_last, 1, peak[0]);
        std::printf("[scaling] N = %d: %d threads %.2f s, 1 thread %.2f s -> %.2fx faster (grid alone %.2fx)\n", n_last,
                    threads, last.wall, one.wall, one.wall / last.wall, one.grid / last.grid);
    }
    return 0;
}
