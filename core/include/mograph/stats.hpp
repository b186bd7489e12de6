// Means and 95 % confidence intervals over seeds (Student's t): the experiments report every
// metric as mean [lo, hi] over N independent seeds, never one seed.
#pragma once
#include <vector>

namespace mograph {

// The 0.975 quantile of Student's t with df >= 1 degrees of freedom (two-sided 95 %): a table
// for df <= 30, the Cornish-Fisher expansion beyond (error < 1e-6 there). No transcendentals, so
// the same bits natively and in WASM.
double t_quantile_975(int df);

struct Interval {
    int n = 0;
    double mean = 0;
    double sd = 0;        // sample standard deviation (n - 1 in the denominator)
    double half = 0;      // half-width of the 95 % interval; 0 when n < 2 (no interval: see has_ci)
    bool has_ci() const { return n >= 2; }
    double lo() const { return mean - half; }
    double hi() const { return mean + half; }
};

// Mean and 95 % interval of the mean, mean +- t(n-1) sd / sqrt(n).
Interval mean_ci95(const std::vector<double>& x);
// The same for the paired differences a[i] - b[i] (seed i of two configurations); the vectors
// must have the same length (else std::invalid_argument).
Interval paired_difference_ci95(const std::vector<double>& a, const std::vector<double>& b);

}  // namespace mograph
