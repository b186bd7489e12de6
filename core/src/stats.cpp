#include "mograph/stats.hpp"

#include <cmath>
#include <stdexcept>

namespace mograph {

double t_quantile_975(int df) {
    // Computed by integrating the t density (Simpson, bisection on the CDF); they agree with the
    // published tables to every printed digit.
    static const double table[30] = {
        12.7062047362, 4.3026527297, 3.1824463053, 2.7764451052, 2.5705818356, 2.4469118511, 2.3646242516,
        2.3060041352,  2.2621571628, 2.2281388520, 2.2009851601, 2.1788128297, 2.1603686565, 2.1447866879,
        2.1314495456,  2.1199052992, 2.1098155778, 2.1009220402, 2.0930240544, 2.0859634473, 2.0796138447,
        2.0738730679,  2.0686576104, 2.0638985616, 2.0595385528, 2.0555294386, 2.0518305165, 2.0484071418,
        2.0452296421,  2.0422724563};
    if (df < 1) throw std::invalid_argument("t_quantile_975: df must be >= 1");
    if (df <= 30) return table[df - 1];
    const double z = 1.959963984540054, v = double(df);
    const double z2 = z * z, z3 = z2 * z, z5 = z3 * z2, z7 = z5 * z2, z9 = z7 * z2;
    const double g1 = (z3 + z) / 4;
    const double g2 = (5 * z5 + 16 * z3 + 3 * z) / 96;
    const double g3 = (3 * z7 + 19 * z5 + 17 * z3 - 15 * z) / 384;
    const double g4 = (79 * z9 + 776 * z7 + 1482 * z5 - 1920 * z3 - 945 * z) / 92160;
    return z + g1 / v + g2 / (v * v) + g3 / (v * v * v) + g4 / (v * v * v * v);
}

Interval mean_ci95(const std::vector<double>& x) {
    Interval r;
    r.n = int(x.size());
    if (r.n == 0) return r;
    double s = 0;
    for (double v : x) s += v;
    r.mean = s / r.n;
    if (r.n < 2) return r;
    double ss = 0;
    for (double v : x) ss += (v - r.mean) * (v - r.mean);
    r.sd = std::sqrt(ss / (r.n - 1));
    r.half = t_quantile_975(r.n - 1) * r.sd / std::sqrt(double(r.n));
    return r;
}

Interval paired_difference_ci95(const std::vector<double>& a, const std::vector<double>& b) {
    if (a.size() != b.size()) throw std::invalid_argument("paired_difference_ci95: the two samples differ in size");
    std::vector<double> d(a.size());
    for (size_t i = 0; i < a.size(); ++i) d[i] = a[i] - b[i];
    return mean_ci95(d);
}

}  // namespace mograph
