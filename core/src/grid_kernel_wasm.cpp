// The WebAssembly SIMD grid kernel (grid_kernel.hpp), 128-bit like SSE2.
#if defined(__EMSCRIPTEN__)
namespace mograph::gridk {
namespace {
using VF = float __attribute__((vector_size(16)));
constexpr int kLanes = 4;
constexpr int kRows = 3, kVecs = 1;
}  // namespace
}  // namespace mograph::gridk

#include "grid_kernel_impl.hpp"

namespace mograph::gridk {
extern const Kernel kernel_wasm = make_kernel("wasm");
}  // namespace mograph::gridk
#endif
