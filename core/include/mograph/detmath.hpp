// Deterministic sin, cos, atan2, acos, exp, log, pow, hypot.
//
// Why: glibc (native) and musl (emscripten) implement libm differently, so std::sin can differ in
// the last bit between the CLI and the browser, and "same seed, same result, bit for bit" would
// break. These follow fdlibm's kernels using only + - * / and std::sqrt / std::ldexp / std::frexp
// (exact in IEEE 754), so they give the same bits on every platform. Error is about 1 ulp.
#pragma once
#include <cmath>
#include <limits>

namespace mograph::det {

constexpr double kPi = 3.14159265358979311600e+00;
constexpr double kPiLo = 1.2246467991473531772e-16;
constexpr double kHalfPi = 1.57079632679489655800e+00;

namespace detail {
inline double kernel_sin(double x) {
    const double S1 = -1.66666666666666324348e-01, S2 = 8.33333333332248946124e-03,
                 S3 = -1.98412698298579493134e-04, S4 = 2.75573137070700676789e-06,
                 S5 = -2.50507602534068634195e-08, S6 = 1.58969099521155010221e-10;
    double z = x * x;
    double r = S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)));
    return x + x * z * (S1 + z * r);
}
inline double kernel_cos(double x) {
    const double C1 = 4.16666666666666019037e-02, C2 = -1.38888888888741095749e-03,
                 C3 = 2.48015872894767294178e-05, C4 = -2.75573143513906633035e-07,
                 C5 = 2.08757232129817482790e-09, C6 = -1.13596475577881948265e-11;
    double z = x * x;
    double r = z * (C1 + z * (C2 + z * (C3 + z * (C4 + z * (C5 + z * C6)))));
    double hz = 0.5 * z;
    double w = 1.0 - hz;
    return w + (((1.0 - w) - hz) + z * r);
}
// x = k * pi/2 + r with |r| <= pi/4 (Cody-Waite, three parts; exact enough for |x| < 2^20 * pi/2,
// far beyond any angle in motion data).
inline double reduce(double x, int& quadrant) {
    const double invpio2 = 6.36619772367581382433e-01, pio2_1 = 1.57079632673412561417e+00,
                 pio2_2 = 6.07710050630396597660e-11, pio2_3 = 2.02226624879595063154e-21;
    double k = std::floor(x * invpio2 + 0.5);
    double r = ((x - k * pio2_1) - k * pio2_2) - k * pio2_3;
    long long q = (long long)k;
    quadrant = int(q & 3);
    return r;
}
inline double atan_positive(double x) {  // x >= 0
    static const double atanhi[] = {4.63647609000806093515e-01, 7.85398163397448278999e-01,
                                    9.82793723247329054082e-01, 1.57079632679489655800e+00};
    static const double atanlo[] = {2.26987774529616870924e-17, 3.06161699786838301793e-17,
                                    1.39033110312309984516e-17, 6.12323399573676603587e-17};
    static const double aT[] = {3.33333333333329318027e-01, -1.99999999998764832476e-01,
                                1.42857142725034663711e-01, -1.11111104054623557880e-01,
                                9.09088713343650656196e-02, -7.69187620504482999495e-02,
                                6.66107313738753120669e-02, -5.83357013379057348645e-02,
                                4.97687799461593236017e-02, -3.65315727442169155270e-02,
                                1.62858201153657823623e-02};
    if (x >= 7.37869762948382064640e+19) return atanhi[3] + atanlo[3];
    int id;
    if (x < 0.4375) {
        id = -1;
    } else if (x < 0.6875) {
        id = 0; x = (2.0 * x - 1.0) / (2.0 + x);
    } else if (x < 1.1875) {
        id = 1; x = (x - 1.0) / (x + 1.0);
    } else if (x < 2.4375) {
        id = 2; x = (x - 1.5) / (1.0 + 1.5 * x);
    } else {
        id = 3; x = -1.0 / x;
    }
    double z = x * x, w = z * z;
    double s1 = z * (aT[0] + w * (aT[2] + w * (aT[4] + w * (aT[6] + w * (aT[8] + w * aT[10])))));
    double s2 = w * (aT[1] + w * (aT[3] + w * (aT[5] + w * (aT[7] + w * aT[9]))));
    if (id < 0) return x - x * (s1 + s2);
    return atanhi[id] - ((x * (s1 + s2) - atanlo[id]) - x);
}
}  // namespace detail

inline double sin(double x) {
    if (!std::isfinite(x)) return std::numeric_limits<double>::quiet_NaN();
    if (std::fabs(x) < 0.78539816339744830962) return detail::kernel_sin(x);
    int q;
    double r = detail::reduce(x, q);
    switch (q) {
        case 0: return detail::kernel_sin(r);
        case 1: return detail::kernel_cos(r);
        case 2: return -detail::kernel_sin(r);
        default: return -detail::kernel_cos(r);
    }
}

inline double cos(double x) {
    if (!std::isfinite(x)) return std::numeric_limits<double>::quiet_NaN();
    if (std::fabs(x) < 0.78539816339744830962) return detail::kernel_cos(x);
    int q;
    double r = detail::reduce(x, q);
    switch (q) {
        case 0: return detail::kernel_cos(r);
        case 1: return -detail::kernel_sin(r);
        case 2: return -detail::kernel_cos(r);
        default: return detail::kernel_sin(r);
    }
}

inline double atan(double x) {
    if (std::isnan(x)) return x;
    return x < 0 ? -detail::atan_positive(-x) : detail::atan_positive(x);
}

inline double atan2(double y, double x) {
    if (std::isnan(x) || std::isnan(y)) return std::numeric_limits<double>::quiet_NaN();
    if (y == 0.0) return std::signbit(x) ? std::copysign(kPi, y) : std::copysign(0.0, y);
    if (x == 0.0) return std::copysign(kHalfPi, y);
    if (std::isinf(x) || std::isinf(y)) {
        if (std::isinf(x) && std::isinf(y))
            return std::copysign(x > 0 ? 0.25 * kPi : 0.75 * kPi, y);
        if (std::isinf(x)) return x > 0 ? std::copysign(0.0, y) : std::copysign(kPi, y);
        return std::copysign(kHalfPi, y);
    }
    double a = detail::atan_positive(std::fabs(y / x));
    if (x > 0) return std::copysign(a, y);
    return std::copysign(kPi - (a - kPiLo), y);
}

inline double acos(double x) {
    if (std::isnan(x) || x > 1.0 || x < -1.0) return std::numeric_limits<double>::quiet_NaN();
    return atan2(std::sqrt((1.0 - x) * (1.0 + x)), x);
}

inline double exp(double x) {
    if (std::isnan(x)) return x;
    if (x > 709.782712893383973096) return std::numeric_limits<double>::infinity();
    if (x < -745.13321910194110842) return 0.0;
    const double invln2 = 1.44269504088896338700e+00, ln2hi = 6.93147180369123816490e-01,
                 ln2lo = 1.90821492927058770002e-10;
    const double P1 = 1.66666666666666019037e-01, P2 = -2.77777777770155933842e-03,
                 P3 = 6.61375632143793436117e-05, P4 = -1.65339022054652515390e-06,
                 P5 = 4.13813679705723846039e-08;
    double k = std::floor(x * invln2 + 0.5);
    double hi = x - k * ln2hi, lo = k * ln2lo;
    double r = hi - lo;
    double t = r * r;
    double c = r - t * (P1 + t * (P2 + t * (P3 + t * (P4 + t * P5))));
    double y = 1.0 - ((lo - (r * c) / (2.0 - c)) - hi);
    return std::ldexp(y, int(k));
}

inline double log(double x) {
    if (std::isnan(x) || x < 0) return std::numeric_limits<double>::quiet_NaN();
    if (x == 0) return -std::numeric_limits<double>::infinity();
    if (std::isinf(x)) return x;
    const double ln2hi = 6.93147180369123816490e-01, ln2lo = 1.90821492927058770002e-10;
    const double Lg1 = 6.666666666666735130e-01, Lg2 = 3.999999999940941908e-01,
                 Lg3 = 2.857142874366239149e-01, Lg4 = 2.222219843214978396e-01,
                 Lg5 = 1.818357216161805012e-01, Lg6 = 1.531383769920937332e-01,
                 Lg7 = 1.479819860511658591e-01;
    int e;
    double m = std::frexp(x, &e);  // x = m * 2^e, m in [0.5, 1)
    if (m < 0.70710678118654752440) { m *= 2.0; --e; }
    double k = e, f = m - 1.0;
    double s = f / (2.0 + f), z = s * s, w = z * z;
    double t1 = w * (Lg2 + w * (Lg4 + w * Lg6));
    double t2 = z * (Lg1 + w * (Lg3 + w * (Lg5 + w * Lg7)));
    double R = t2 + t1, hfsq = 0.5 * f * f;
    return k * ln2hi - ((hfsq - (s * (hfsq + R) + k * ln2lo)) - f);
}

// a^b for a > 0 (what discounting per second needs: gamma^duration).
inline double pow(double a, double b) {
    if (a == 1.0 || b == 0.0) return 1.0;
    return exp(b * log(a));
}

// An angle wrapped into [0, 2 pi). fmod is exact, so this gives the same bits everywhere.
inline double wrap_two_pi(double a) {
    const double two_pi = 2.0 * kPi;
    a = std::fmod(a, two_pi);
    if (a < 0) a += two_pi;
    if (a >= two_pi) a = 0;  // a hair below 0, plus 2 pi, can round up to 2 pi
    return a;
}

// An angle wrapped into (-pi, pi]: a heading change.
inline double wrap_pi(double a) {
    const double two_pi = 2.0 * kPi;
    a = std::fmod(a, two_pi);
    if (a <= -kPi) a += two_pi;
    if (a > kPi) a -= two_pi;
    return a;
}

// Planar length: std::hypot is not correctly rounded and glibc's and musl's differ in the last bit.
// sqrt(x*x + y*y) is exact IEEE arithmetic (no overflow concern for lengths in metres).
inline double hypot(double x, double y) { return std::sqrt(x * x + y * y); }

}  // namespace mograph::det
