// The 128-bit grid kernel (grid_kernel.hpp): SSE2 on x86-64 (the baseline every x86-64 CPU runs),
// NEON or any other 128-bit vector unit elsewhere. WebAssembly has its own (grid_kernel_wasm.cpp).
#ifndef __EMSCRIPTEN__
namespace mograph::gridk {
namespace {
using VF = float __attribute__((vector_size(16)));
constexpr int kLanes = 4;
#ifndef MOGRAPH_GRIDK_ROWS  // register block (measured best of 1-4 rows x 1-4 vectors here: 38 GFLOP/s)
#define MOGRAPH_GRIDK_ROWS 1
#define MOGRAPH_GRIDK_VECS 4
#endif
constexpr int kRows = MOGRAPH_GRIDK_ROWS, kVecs = MOGRAPH_GRIDK_VECS;
}  // namespace
}  // namespace mograph::gridk

#include "grid_kernel_impl.hpp"

namespace mograph::gridk {
#if defined(__x86_64__) || defined(__i386__)
extern const Kernel kernel_sse2 = make_kernel("sse2");
#else
extern const Kernel kernel_sse2 = make_kernel("generic");
#endif
}  // namespace mograph::gridk
#endif
