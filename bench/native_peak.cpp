// Eigen's float GEMM built with -march=native (this file only, see CMakeLists.txt): the machine's
// peak that bench_grid compares the grid kernel with. Eigen's namespace is renamed here, so none of
// its inline functions built for this CPU can be merged into the rest of the (baseline) program.
#include <algorithm>
#include <chrono>

// The rest of the program runs Eigen scalar (CMakeLists: EIGEN_DONT_VECTORIZE, for the same bits
// on every target); the baseline is Eigen at its best on this CPU.
#undef EIGEN_DONT_VECTORIZE
#define Eigen EigenNative
#include <Eigen/Core>

// The best time of one product of two n x n float matrices, over `reps` products after a first
// one (which pays for page faults and the clock ramping up). *sink keeps the work.
double native_sgemm_seconds(int n, int reps, float* sink) {
    using M = EigenNative::Matrix<float, EigenNative::Dynamic, EigenNative::Dynamic>;
    const M a = M::Random(n, n), b = M::Random(n, n);
    M c(n, n);
    c.noalias() = a * b;
    double best = 1e300;
    for (int r = 0; r < reps; ++r) {
        const auto t0 = std::chrono::steady_clock::now();
        c.noalias() = a * b;
        best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    *sink += c(0, 0);
    return best;
}

// The instruction sets this file was built with (what -march=native gave Eigen).
const char* native_simd() { return EigenNative::SimdInstructionSetsInUse(); }
