// Means and 95 % intervals over seeds, against published Student t tables and hand sums.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "mograph/stats.hpp"

using namespace mograph;

TEST(Stats, StudentTQuantilesMatchThePublishedTable) {
    // Two-sided 95 % (the 0.975 quantile), from any statistics textbook's t table.
    const struct { int df; double t; } table[] = {{1, 12.706}, {2, 4.303}, {3, 3.182}, {4, 2.776}, {5, 2.571},
                                                  {10, 2.228}, {19, 2.093}, {20, 2.086}, {29, 2.045}, {30, 2.042},
                                                  {40, 2.021}, {60, 2.000}, {120, 1.980}};
    for (const auto& r : table) EXPECT_NEAR(t_quantile_975(r.df), r.t, 0.0006) << "df " << r.df;
    EXPECT_NEAR(t_quantile_975(100000), 1.95996, 1e-4);  // the normal quantile
    // The expansion beyond the table joins it smoothly: df 31 lies between df 30 and df 40.
    EXPECT_LT(t_quantile_975(31), t_quantile_975(30));
    EXPECT_GT(t_quantile_975(31), t_quantile_975(40));
    EXPECT_THROW(t_quantile_975(0), std::invalid_argument);
}

TEST(Stats, MeanAndIntervalByHand) {
    // 1..5: mean 3, sample sd sqrt(2.5), half-width t(4) sd / sqrt(5) = 2.776 * 1.5811 / 2.2361.
    Interval iv = mean_ci95({1, 2, 3, 4, 5});
    EXPECT_EQ(iv.n, 5);
    EXPECT_DOUBLE_EQ(iv.mean, 3.0);
    EXPECT_NEAR(iv.sd, std::sqrt(2.5), 1e-15);
    EXPECT_NEAR(iv.half, 2.7764451052 * std::sqrt(2.5) / std::sqrt(5.0), 1e-9);
    EXPECT_NEAR(iv.lo(), 3.0 - 1.9632, 1e-4);
    EXPECT_TRUE(iv.has_ci());
    Interval one = mean_ci95({0.7});
    EXPECT_FALSE(one.has_ci());
    EXPECT_EQ(one.mean, 0.7);
    EXPECT_EQ(one.half, 0.0);
    EXPECT_EQ(mean_ci95({}).n, 0);
    Interval same = mean_ci95({2, 2, 2});
    EXPECT_EQ(same.half, 0.0);
}

TEST(Stats, PairedDifferenceIsTheIntervalOfTheDifferences) {
    // a - b = {1, 1, 2, 0}: mean 1, sd sqrt(2/3).
    Interval d = paired_difference_ci95({3, 4, 7, 1}, {2, 3, 5, 1});
    EXPECT_DOUBLE_EQ(d.mean, 1.0);
    EXPECT_NEAR(d.sd, std::sqrt(2.0 / 3.0), 1e-15);
    EXPECT_NEAR(d.half, 3.1824463053 * std::sqrt(2.0 / 3.0) / 2.0, 1e-9);
    EXPECT_THROW(paired_difference_ci95({1, 2}, {1}), std::invalid_argument);
}
