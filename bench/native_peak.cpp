// Eigen's float GEMM built with -march=native (this file only, see CMakeLists.txt): the machine's
// peak that bench_grid compares the grid kernel with. Eigen's namespace is renamed here, so none of
// its inline functions built for this CPU can be merged into the rest of the (baseline) program.
#define Eigen EigenNative
#include <Eigen/Core>

// reps products of two random n x n float matrices; returns a value so the work is kept.
float native_sgemm(int n, int reps) {
    using M = EigenNative::Matrix<float, EigenNative::Dynamic, EigenNative::Dynamic>;
    const M a = M::Random(n, n), b = M::Random(n, n);
    M c(n, n);
    for (int r = 0; r < reps; ++r) c.noalias() = a * b;
    return c(0, 0);
}

// The instruction sets this file was built with (what -march=native gave Eigen).
const char* native_simd() { return EigenNative::SimdInstructionSetsInUse(); }
