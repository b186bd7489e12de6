// The WebAssembly SIMD grid kernel (grid_kernel.hpp), 128-bit like SSE2. The products' register
// block is written with wasm_simd128.h the way XNNPACK's kernels are: each row's x, z, y come in
// with one v128.load32_splat each, the column vectors with one v128.load each, and the block's
// accumulators stay in locals (which V8 keeps in registers). The arithmetic is the shared formula
// term for term (grid_kernel_impl.hpp), so the bits are those of every other variant.
#if defined(__EMSCRIPTEN__)
#include <wasm_simd128.h>

namespace mograph::gridk {
namespace {
using VF = float __attribute__((vector_size(16)));
constexpr int kLanes = 4;
#ifndef MOGRAPH_GRIDK_ROWS  // register block: 1 x 2 measured best in Node 20 here (43 GFLOP/s; 3 x 1: 31)
#define MOGRAPH_GRIDK_ROWS 1
#define MOGRAPH_GRIDK_VECS 2
#endif
constexpr int kRows = MOGRAPH_GRIDK_ROWS, kVecs = MOGRAPH_GRIDK_VECS;
}  // namespace
}  // namespace mograph::gridk

#define MOGRAPH_GRIDK_CUSTOM_BLOCK
#include "grid_kernel_impl.hpp"

namespace mograph::gridk {
namespace {

template <int R, int V>
void block(const float* __restrict a, int P, const float* __restrict b, float* G, float* H, float* Y,
                  size_t ld) {
    v128_t g[R][V], h[R][V], y[R][V];
    for (int r = 0; r < R; ++r)
        for (int v = 0; v < V; ++v) g[r][v] = h[r][v] = y[r][v] = wasm_f32x4_splat(0.0f);
    const size_t sa = size_t(3) * P;
    for (int p = 0; p < P; ++p) {
        const float* bp = b + size_t(p) * 3 * kPanel;
        v128_t bx[V], bz[V], by[V];
        for (int v = 0; v < V; ++v) {
            bx[v] = wasm_v128_load(bp + v * kLanes);
            bz[v] = wasm_v128_load(bp + kPanel + v * kLanes);
            by[v] = wasm_v128_load(bp + 2 * kPanel + v * kLanes);
        }
        for (int r = 0; r < R; ++r) {
            const float* ar = a + r * sa + 3 * p;
            const v128_t ax = wasm_v128_load32_splat(ar), az = wasm_v128_load32_splat(ar + 1),
                         ay = wasm_v128_load32_splat(ar + 2);
            for (int v = 0; v < V; ++v) {
                g[r][v] = wasm_f32x4_add(g[r][v], wasm_f32x4_add(wasm_f32x4_mul(ax, bx[v]), wasm_f32x4_mul(az, bz[v])));
                h[r][v] = wasm_f32x4_add(h[r][v], wasm_f32x4_sub(wasm_f32x4_mul(ax, bz[v]), wasm_f32x4_mul(az, bx[v])));
                y[r][v] = wasm_f32x4_add(y[r][v], wasm_f32x4_mul(ay, by[v]));
            }
        }
    }
    for (int r = 0; r < R; ++r)
        for (int v = 0; v < V; ++v) {
            wasm_v128_store(G + r * ld + v * kLanes, g[r][v]);
            wasm_v128_store(H + r * ld + v * kLanes, h[r][v]);
            wasm_v128_store(Y + r * ld + v * kLanes, y[r][v]);
        }
}

}  // namespace

extern const Kernel kernel_wasm = make_kernel("wasm");
}  // namespace mograph::gridk
#endif
