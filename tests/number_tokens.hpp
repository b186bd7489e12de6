// Tokens for the one number grammar of the text loaders and schedules (core/src/text_scan.hpp),
// shared by test_bvh, test_asf_amc and test_schedule so every format is held to the same list.
// The value of an accepted token is checked against strtod (glibc, correctly rounded), an
// independent reader; rejected tokens must give an error naming them.
#pragma once
#include <cstdlib>
#include <string>
#include <vector>

namespace mograph::test {

// Non-negative so a field that must be >= 0 can take them too; signed forms follow below.
inline std::vector<std::string> accepted_numbers() {
    return {"1", "1.", ".5", "007", "0.1", "1e5", "1E+5", "2.5e-3", "123456789012345678901234567890",
            "4.9e-324",                 // the smallest subnormal
            "1e-400", "2e-324",         // round to 0 (BVH rejected these before text_scan)
            "0." + std::string(150, '0') + "1e150"};  // any length (BVH capped 100, ASF 79)
}
inline std::vector<std::string> signed_numbers() { return {"-1", "+1", "-.5", "+2.5e-3", "-0"}; }

// Not numbers: trailing junk, hexadecimal (strtod took it in ASF/AMC before), bad signs.
inline std::vector<std::string> not_numbers() {
    return {"0x10", "0x1p3", "1e", "1.2abc", "90,5", "+-1", "--1", ".", "e5", "1..2", "+", "-", "1e+", "1_0"};
}
// Reported as "expected a finite number".
inline std::vector<std::string> non_finite_numbers() {
    return {"inf", "-inf", "+inf", "Infinity", "nan", "NaN", "-nan", "1e999", "-1e400"};
}

inline double strtod_value(const std::string& t) { return std::strtod(t.c_str(), nullptr); }

}  // namespace mograph::test
