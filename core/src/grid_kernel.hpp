// The distance grid's inner loops (internal to core): frame products, window sums, Eq.1's
// residual and the local-minimum masks, in one variant per instruction set.
//
// Why the variants give the same bits: every output is computed by the same scalar expression,
// in the same order, whatever the vector width. The products vectorise across output columns, so
// each entry is a plain sequential sum over the points p = 0 .. P-1 (multiply, then add; no FMA,
// -ffp-contract=off); the window sums add the k terms of a diagonal in order m = 0 .. k-1; the
// residual and the masks are elementwise. No variant reassociates a sum.
//
// The three frame products per frame pair (u, v), summed over points p (features already weighted):
//   G(u, v) = sum_p (x_u x_v + z_u z_v)      symmetric in (u, v), bit for bit
//   H(u, v) = sum_p (x_u z_v - z_u x_v)      antisymmetric bit for bit: each term is one rounded
//                                            difference of two products, which flips sign exactly
//   Y(u, v) = sum_p y_u y_v                  symmetric
// so a clip's grid against itself is symmetric bit for bit (distance_grid.cpp computes one half).
#pragma once
#include <cstddef>
#include <cstdint>

namespace mograph::gridk {

// Columns are packed in panels of kPanel frames: for each point p, kPanel x values, then kPanel
// z, then kPanel y (see pack_columns). Rows are packed per frame as (x, z, y) per point.
constexpr int kPanel = 16;

struct Kernel {
    const char* name;  // "sse2", "avx2", "avx512", "wasm", "generic"
    // G, H, Y (rows x panels*kPanel, row-major with leading dimension ld) of packed rows `a`
    // (rows x 3P) against packed column panels `b`.
    void (*products)(const float* a, int rows, const float* b, int panels, int P, float* G, float* H, float* Y,
                     size_t ld);
    // out[c] = sum_{m<k} g[m * ld + m + c] for c < C, added in order of m.
    void (*diagonal_sum)(const float* g, size_t ld, int k, int C, float* out);
    // Centroid sums of one row of window pairs (distance_grid.cpp): a points at the row's window
    // start in clip a, b at the first column's window start in clip b (centroid arrays, scaled).
    // direct: qd[c] = sum_{m<k} (ax[m] bx[c+m] + az[m] bz[c+m]),
    //         qc[c] = sum_{m<k} (ax[m] bz[c+m] - bx[c+m] az[m]), added in order of m from 0.
    void (*centroid_direct_row)(int k, const double* ax, const double* az, const double* bx, const double* bz, int C,
                                double* qd, double* qc);
    // step, for c in [1, C): one step down the diagonal from the previous row's (c - 1): drop
    // the frame pair (ax[-1], b[c-1]), add (ax[k-1], b[c+k-1]), as (prev - old) + new.
    void (*centroid_step_row)(int k, const double* ax, const double* az, const double* bx, const double* bz, int C,
                              const double* pd, const double* pc, double* qd, double* qc);
    // One row of Eq.1 residuals (distance_grid.hpp):
    //   dot = gw + (qd - (ma_x mb_x + ma_z mb_z)), cross = hw + (qc - (ma_x mb_z - ma_z mb_x)),
    //   d = (sa + sb - 2 yw) - 2 sqrt(dot^2 + cross^2), out = max(d, 0).
    void (*residual_row)(int C, double sa, double max_, double maz, const double* sb, const double* mbx,
                         const double* mbz, const double* qd, const double* qc, const float* gw, const float* hw,
                         const float* yw, float* out);
    // Local-minimum masks of one row `mid` (with its neighbours `up`, `dn`), entries c in [0, C),
    // reading columns -1 .. C. Bit 0: smaller than every neighbour in the order (value, row,
    // column); bit 1: the same in the order (value, column, row), i.e. the rule of the transposed
    // grid. Both need strictly smaller than the earlier neighbours and not larger than the later.
    void (*minima_row)(const float* up, const float* mid, const float* dn, int C, uint8_t* mask);
};

// Every variant built into this binary (best last), whether or not the CPU runs it.
const Kernel* const* compiled_kernels(int* count);
// Whether this CPU runs variant `k`.
bool cpu_runs(const Kernel& k);
// The variant to use: $MOGRAPH_SIMD if set (one of the names; InputError if unknown or not
// supported by this CPU), else the best the CPU runs. Read on every call, so tests can switch.
const Kernel& select_kernel();

// Column panels for frames [v0, v0 + n) of per-frame features fx, fz, fy (frames x P each,
// row-major): ceil(n / kPanel) panels, frames past n zero. out holds panels * 3 * P * kPanel floats.
void pack_columns(const float* fx, const float* fz, const float* fy, int P, int v0, int n, float* out);
// Rows for frames [u0, u0 + n): out[r * 3P + 3p + {0, 1, 2}] = x, z, y.
void pack_rows(const float* fx, const float* fz, const float* fy, int P, int u0, int n, float* out);

}  // namespace mograph::gridk
