// The body of one grid-kernel variant (grid_kernel.hpp), included once per instruction set by
// grid_kernel_<isa>.cpp, each compiled with its own target flags. Everything here has internal
// linkage (anonymous namespace) and uses no library templates, so no code built for one
// instruction set can be merged into another variant or into the rest of the program.
//
// Include after defining, in the including file:
//   using VF = float __attribute__((vector_size(BYTES)));   constexpr int kLanes = BYTES / 4;
//   constexpr int kRows = ..., kVecs = ...;                  // register block: rows x vectors
// The products kernel keeps kRows x kVecs x 3 accumulators in registers.
#pragma once
#include <cstddef>
#include <cstdint>

#include "grid_kernel.hpp"

namespace mograph::gridk {
namespace {

inline VF load(const float* p) {
    VF v;
    __builtin_memcpy(&v, p, sizeof v);
    return v;
}
inline void store(float* p, VF v) { __builtin_memcpy(p, &v, sizeof v); }
inline VF zero() { return VF{}; }

#ifdef MOGRAPH_GRIDK_CUSTOM_BLOCK  // defined by the including file, after this one
template <int R, int V>
void block(const float* __restrict a, int P, const float* __restrict b, float* G, float* H, float* Y, size_t ld);
#else
// R rows x V vectors of columns (V * kLanes columns starting at b) over all P points. Each output
// is sum_p of one term, added in order from 0, exactly as the scalar formula in grid_kernel.hpp.
template <int R, int V>
void block(const float* __restrict a, int P, const float* __restrict b, float* G, float* H, float* Y,
                  size_t ld) {
    VF g[R][V], h[R][V], y[R][V];
    for (int r = 0; r < R; ++r)
        for (int v = 0; v < V; ++v) g[r][v] = h[r][v] = y[r][v] = zero();
    const size_t sa = size_t(3) * P;
    for (int p = 0; p < P; ++p) {
        const float* bp = b + size_t(p) * 3 * kPanel;
        VF bx[V], bz[V], by[V];
        for (int v = 0; v < V; ++v) {
            bx[v] = load(bp + v * kLanes);
            bz[v] = load(bp + kPanel + v * kLanes);
            by[v] = load(bp + 2 * kPanel + v * kLanes);
        }
        for (int r = 0; r < R; ++r) {
            const float* ar = a + r * sa + 3 * p;
            const float ax = ar[0], az = ar[1], ay = ar[2];  // scalar op vector: a broadcast
            for (int v = 0; v < V; ++v) {
                g[r][v] = g[r][v] + (ax * bx[v] + az * bz[v]);
                h[r][v] = h[r][v] + (ax * bz[v] - az * bx[v]);
                y[r][v] = y[r][v] + ay * by[v];
            }
        }
    }
    for (int r = 0; r < R; ++r)
        for (int v = 0; v < V; ++v) {
            store(G + r * ld + v * kLanes, g[r][v]);
            store(H + r * ld + v * kLanes, h[r][v]);
            store(Y + r * ld + v * kLanes, y[r][v]);
        }
}
#endif

void products(const float* a, int rows, const float* b, int panels, int P, float* G, float* H, float* Y,
              size_t ld) {
    constexpr int W = kVecs * kLanes;  // columns per block
    static_assert(kPanel % W == 0, "a block must tile the panel");
    const size_t sa = size_t(3) * P, sb = size_t(3) * P * kPanel;
    for (int q = 0; q < panels; ++q)  // panel outer: its 3P x kPanel floats stay in L1
        for (int s = 0; s < kPanel; s += W) {
            const float* bq = b + q * sb + s;
            const size_t col = size_t(q) * kPanel + s;
            int r = 0;
            for (; r + kRows <= rows; r += kRows)
                block<kRows, kVecs>(a + r * sa, P, bq, G + r * ld + col, H + r * ld + col, Y + r * ld + col, ld);
            for (; r < rows; ++r)
                block<1, kVecs>(a + r * sa, P, bq, G + r * ld + col, H + r * ld + col, Y + r * ld + col, ld);
        }
}

// Columns in chunks kept in registers while the k terms are added (the same order as a plain
// loop over m, so the same bits); the tail one column at a time.
template <class T>
void diagonal_sum(const T* __restrict g, size_t ld, int k, int C, T* __restrict out) {
    constexpr int kChunk = 64;
    int c = 0;
    for (; c + kChunk <= C; c += kChunk) {
        T acc[kChunk];
        for (int q = 0; q < kChunk; ++q) acc[q] = g[c + q];
        for (int m = 1; m < k; ++m) {
            const T* __restrict gm = g + size_t(m) * ld + size_t(m) + size_t(c);
            for (int q = 0; q < kChunk; ++q) acc[q] += gm[q];
        }
        for (int q = 0; q < kChunk; ++q) out[c + q] = acc[q];
    }
    for (; c < C; ++c) {
        T acc = g[c];
        for (int m = 1; m < k; ++m) acc += g[size_t(m) * ld + size_t(m) + size_t(c)];
        out[c] = acc;
    }
}
void diagonal_sum_f(const float* g, size_t ld, int k, int C, float* out) { diagonal_sum(g, ld, k, C, out); }

void centroid_direct_row(int k, const double* __restrict ax, const double* __restrict az, const double* __restrict bx,
                         const double* __restrict bz, int C, double* __restrict qd, double* __restrict qc) {
    for (int c = 0; c < C; ++c) qd[c] = qc[c] = 0.0;
    for (int m = 0; m < k; ++m) {
        const double axm = ax[m], azm = az[m];
        const double* __restrict bxm = bx + m;
        const double* __restrict bzm = bz + m;
        for (int c = 0; c < C; ++c) {
            qd[c] += axm * bxm[c] + azm * bzm[c];
            qc[c] += axm * bzm[c] - bxm[c] * azm;
        }
    }
}

void centroid_step_row(int k, const double* __restrict ax, const double* __restrict az, const double* __restrict bx,
                       const double* __restrict bz, int C, const double* __restrict pd, const double* __restrict pc,
                       double* __restrict qd, double* __restrict qc) {
    const double a_ox = ax[-1], a_oz = az[-1], a_nx = ax[k - 1], a_nz = az[k - 1];
    for (int c = 1; c < C; ++c) {
        const int co = c - 1, cn = c + k - 1;
        qd[c] = (pd[co] - (a_ox * bx[co] + a_oz * bz[co])) + (a_nx * bx[cn] + a_nz * bz[cn]);
        qc[c] = (pc[co] - (a_ox * bz[co] - bx[co] * a_oz)) + (a_nx * bz[cn] - bx[cn] * a_nz);
    }
}

void residual_row(int C, double sa, double max_, double maz, const double* __restrict sb,
                  const double* __restrict mbx, const double* __restrict mbz, const double* __restrict qd,
                  const double* __restrict qc, const float* __restrict gw, const float* __restrict hw,
                  const float* __restrict yw, float* __restrict out) {
    for (int c = 0; c < C; ++c) {
        const double dot = double(gw[c]) + (qd[c] - (max_ * mbx[c] + maz * mbz[c]));
        const double cross = double(hw[c]) + (qc[c] - (max_ * mbz[c] - maz * mbx[c]));
        const double d = ((sa + sb[c]) - 2.0 * double(yw[c])) - 2.0 * __builtin_sqrt(dot * dot + cross * cross);
        out[c] = float(0.5 * (d + __builtin_fabs(d)));  // max(d, 0) exactly, without a branch
    }
}

void minima_row(const float* __restrict up, const float* __restrict mid, const float* __restrict dn, int C,
                uint8_t* __restrict mask) {
    for (int c = 0; c < C; ++c) {
        const float v = mid[c];
        // neighbours earlier than (row, c) in both orders, and later in both
        const bool both = (up[c - 1] > v) & (up[c] > v) & (mid[c - 1] > v) & (mid[c + 1] >= v) & (dn[c] >= v) &
                          (dn[c + 1] >= v);
        const bool by_row = (up[c + 1] > v) & (dn[c - 1] >= v);  // up-right earlier, down-left later
        const bool by_col = (up[c + 1] >= v) & (dn[c - 1] > v);  // down-left earlier, up-right later
        mask[c] = uint8_t(both & by_row) | uint8_t(uint8_t(both & by_col) << 1);
    }
}

constexpr Kernel make_kernel(const char* name) {
    return Kernel{name, products, diagonal_sum_f, centroid_direct_row, centroid_step_row, residual_row, minima_row};
}

}  // namespace
}  // namespace mograph::gridk
