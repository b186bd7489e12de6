// The 512-bit grid kernel (grid_kernel.hpp), built with -mavx512f (no FMA, as every variant).
// Only compiled into x86-64 builds; picked at run time when the CPU has AVX-512F.
#if defined(__AVX512F__)
namespace mograph::gridk {
namespace {
using VF = float __attribute__((vector_size(64)));
constexpr int kLanes = 16;
#ifndef MOGRAPH_GRIDK_ROWS  // register block (measured best here: 180 GFLOP/s (6 or 8 rows: 90-110))
#define MOGRAPH_GRIDK_ROWS 4
#define MOGRAPH_GRIDK_VECS 1
#endif
constexpr int kRows = MOGRAPH_GRIDK_ROWS, kVecs = MOGRAPH_GRIDK_VECS;
}  // namespace
}  // namespace mograph::gridk

#include "grid_kernel_impl.hpp"

namespace mograph::gridk {
extern const Kernel kernel_avx512 = make_kernel("avx512");
}  // namespace mograph::gridk
#endif
