// Picking the grid kernel variant (grid_kernel.hpp) and packing its operands.
#include "grid_kernel.hpp"

#include <cstdlib>
#include <cstring>
#include <string>

#include "mograph/error.hpp"

namespace mograph::gridk {

#if defined(__EMSCRIPTEN__)
extern const Kernel kernel_wasm;
#else
extern const Kernel kernel_sse2;
#endif
#if defined(MOGRAPH_X86_KERNELS)
extern const Kernel kernel_avx2;
extern const Kernel kernel_avx512;
#endif

const Kernel* const* compiled_kernels(int* count) {
    static const Kernel* const all[] = {
#if defined(__EMSCRIPTEN__)
        &kernel_wasm,
#else
        &kernel_sse2,
#endif
#if defined(MOGRAPH_X86_KERNELS)
        &kernel_avx2, &kernel_avx512,
#endif
    };
    *count = int(sizeof all / sizeof all[0]);
    return all;
}

bool cpu_runs(const Kernel& k) {
#if defined(MOGRAPH_X86_KERNELS)
    if (&k == &kernel_avx2) return __builtin_cpu_supports("avx2");
    if (&k == &kernel_avx512) return __builtin_cpu_supports("avx512f");
#endif
    (void)k;
    return true;
}

const Kernel& select_kernel() {
    int n = 0;
    const Kernel* const* all = compiled_kernels(&n);
    const char* want = std::getenv("MOGRAPH_SIMD");
    if (want == nullptr || *want == '\0') {
        for (int i = n - 1; i > 0; --i)
            if (cpu_runs(*all[i])) return *all[i];
        return *all[0];
    }
    std::string names;
    for (int i = 0; i < n; ++i) {
        if (std::strcmp(all[i]->name, want) == 0) {
            if (!cpu_runs(*all[i]))
                throw InputError(std::string("MOGRAPH_SIMD=") + want + ": this CPU does not run that kernel");
            return *all[i];
        }
        names += std::string(i ? ", " : "") + all[i]->name;
    }
    throw InputError(std::string("MOGRAPH_SIMD=") + want + " is not a grid kernel of this build (it has: " + names + ")");
}

void pack_columns(const float* fx, const float* fz, const float* fy, int P, int v0, int n, float* out) {
    const int panels = (n + kPanel - 1) / kPanel;
    std::memset(out, 0, sizeof(float) * size_t(panels) * 3 * P * kPanel);
    for (int f = 0; f < n; ++f) {
        float* panel = out + size_t(f / kPanel) * 3 * P * kPanel + f % kPanel;
        const size_t src = size_t(v0 + f) * P;
        for (int p = 0; p < P; ++p) {
            panel[size_t(p) * 3 * kPanel] = fx[src + p];
            panel[size_t(p) * 3 * kPanel + kPanel] = fz[src + p];
            panel[size_t(p) * 3 * kPanel + 2 * kPanel] = fy[src + p];
        }
    }
}

void pack_rows(const float* fx, const float* fz, const float* fy, int P, int u0, int n, float* out) {
    for (int f = 0; f < n; ++f) {
        const size_t src = size_t(u0 + f) * P;
        float* row = out + size_t(f) * 3 * P;
        for (int p = 0; p < P; ++p) {
            row[3 * p] = fx[src + p];
            row[3 * p + 1] = fz[src + p];
            row[3 * p + 2] = fy[src + p];
        }
    }
}

}  // namespace mograph::gridk
