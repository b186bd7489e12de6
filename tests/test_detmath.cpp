#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "mograph/detmath.hpp"
#include "mograph/rng.hpp"

using namespace mograph;

namespace {
double ulps(double a, double b) {
    if (a == b) return 0;
    return std::fabs(a - b) / std::max(std::numeric_limits<double>::denorm_min(),
                                      std::fabs(std::nextafter(b, 2 * b + 1) - b));
}
}  // namespace

// Our libm must agree with the platform's to ~1 ulp (it exists to be identical across platforms,
// not to be different).
TEST(DetMath, MatchesStdWithinTwoUlps) {
    Rng rng(7);
    for (int i = 0; i < 200000; ++i) {
        double x = (rng.uniform() - 0.5) * 200.0;
        EXPECT_LE(ulps(det::sin(x), std::sin(x)), 2.0) << "sin " << x;
        EXPECT_LE(ulps(det::cos(x), std::cos(x)), 2.0) << "cos " << x;
        double y = (rng.uniform() - 0.5) * 20.0;
        EXPECT_LE(ulps(det::atan2(y, x), std::atan2(y, x)), 2.0) << "atan2 " << y << " " << x;
        double e = (rng.uniform() - 0.5) * 100.0;
        EXPECT_LE(ulps(det::exp(e), std::exp(e)), 2.0) << "exp " << e;
        double l = rng.uniform() * 1000.0 + 1e-9;
        EXPECT_LE(ulps(det::log(l), std::log(l)), 2.0) << "log " << l;
        double c = rng.uniform() * 2 - 1;
        EXPECT_NEAR(det::acos(c), std::acos(c), 1e-14) << "acos " << c;
        if (::testing::Test::HasFailure()) break;
    }
}

TEST(DetMath, SpecialValues) {
    EXPECT_EQ(det::sin(0.0), 0.0);
    EXPECT_EQ(det::cos(0.0), 1.0);
    EXPECT_TRUE(std::isnan(det::sin(NAN)));
    EXPECT_TRUE(std::isnan(det::cos(INFINITY)));
    EXPECT_DOUBLE_EQ(det::atan2(1, -1), 0.75 * M_PI);
    EXPECT_DOUBLE_EQ(det::atan2(-1, -1), -0.75 * M_PI);
    EXPECT_DOUBLE_EQ(det::atan2(0.0, -1.0), M_PI);
    EXPECT_DOUBLE_EQ(det::atan2(1, 0), M_PI / 2);
    EXPECT_EQ(det::exp(0.0), 1.0);
    EXPECT_EQ(det::log(1.0), 0.0);
    EXPECT_NEAR(det::pow(0.95, 2.0), 0.9025, 1e-15);
}

TEST(Rng, SameSeedSameStreamAndUniformRange) {
    Rng a(42), b(42), c(43);
    bool differs = false;
    for (int i = 0; i < 1000; ++i) {
        uint64_t x = a.next();
        EXPECT_EQ(x, b.next());
        differs |= x != c.next();
    }
    EXPECT_TRUE(differs);
    int hist[10] = {};
    for (int i = 0; i < 100000; ++i) {
        uint64_t k = a.below(10);
        ASSERT_LT(k, 10u);
        hist[k]++;
        double u = a.uniform();
        ASSERT_GE(u, 0.0);
        ASSERT_LT(u, 1.0);
    }
    for (int k = 0; k < 10; ++k) EXPECT_NEAR(hist[k], 10000, 500);
}
