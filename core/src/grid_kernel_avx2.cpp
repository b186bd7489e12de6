// The 256-bit grid kernel (grid_kernel.hpp), built with -mavx2 (no FMA: the sums must round like
// every other variant's). Only compiled into x86-64 builds; picked at run time when the CPU has AVX2.
#if defined(__AVX2__)
namespace mograph::gridk {
namespace {
using VF = float __attribute__((vector_size(32)));
constexpr int kLanes = 8;
#ifndef MOGRAPH_GRIDK_ROWS  // register block (measured best here: 78 GFLOP/s)
#define MOGRAPH_GRIDK_ROWS 3
#define MOGRAPH_GRIDK_VECS 2
#endif
constexpr int kRows = MOGRAPH_GRIDK_ROWS, kVecs = MOGRAPH_GRIDK_VECS;
}  // namespace
}  // namespace mograph::gridk

#include "grid_kernel_impl.hpp"

namespace mograph::gridk {
extern const Kernel kernel_avx2 = make_kernel("avx2");
}  // namespace mograph::gridk
#endif
