#include <gtest/gtest.h>

#include <cmath>

#include "mograph/detmath.hpp"
#include "mograph/error.hpp"
#include "mograph/schedule.hpp"

using namespace mograph;

namespace {
std::string error_of(const std::string& text, bool replay = false) {
    try {
        if (replay) parse_replay_schedule(text);
        else parse_training_schedule(text);
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}
}  // namespace

TEST(Schedule, ParsesEpisodeSegmentsAndDirections) {
    Schedule s = parse_training_schedule("2500:+x, 2500:z,2500:-x,2500:-z");
    ASSERT_EQ(s.segments.size(), 4u);
    EXPECT_EQ(s.total(), 10000);
    EXPECT_EQ(s.segments[0].angle, 0.0);
    EXPECT_EQ(s.segments[1].angle, det::kHalfPi);
    EXPECT_EQ(s.segments[2].angle, det::kPi);
    EXPECT_EQ(s.segments[3].angle, 3 * det::kHalfPi);
    EXPECT_EQ(s.segment_of_episode(0), 0);
    EXPECT_EQ(s.segment_of_episode(2499), 0);
    EXPECT_EQ(s.segment_of_episode(2500), 1);
    EXPECT_EQ(s.segment_of_episode(9999), 3);
    EXPECT_EQ(s.text(), "2500:+x,2500:+z,2500:-x,2500:-z");
}

TEST(Schedule, AnglesFromPlusXTowardPlusZ) {
    EXPECT_EQ(parse_direction("90deg"), det::kHalfPi);          // = +z exactly
    EXPECT_EQ(parse_direction("-90deg"), 3 * det::kHalfPi);     // = -z
    EXPECT_EQ(parse_direction("450deg"), det::kHalfPi);
    EXPECT_NEAR(parse_direction("30deg"), det::kPi / 6, 1e-15);
    EXPECT_NEAR(parse_direction("-30deg"), 2 * det::kPi - det::kPi / 6, 1e-15);
    EXPECT_NEAR(parse_direction("1rad"), 1.0, 0);
    double x, z;
    direction_vector(parse_direction("30deg"), x, z);
    EXPECT_NEAR(x, std::sqrt(3.0) / 2, 1e-15);
    EXPECT_NEAR(z, 0.5, 1e-15);
    EXPECT_EQ(direction_label(det::kHalfPi), "+z");
    EXPECT_EQ(direction_label(parse_direction("30deg")), "30deg");
    Schedule s = parse_training_schedule("1000:30deg");
    EXPECT_EQ(s.text(), "1000:30deg");
}

TEST(Schedule, PresetsAreTheSeeds) {
    Schedule e1 = training_preset("exp1");
    ASSERT_EQ(e1.segments.size(), 1u);
    EXPECT_EQ(e1.total(), 10000);
    EXPECT_EQ(e1.segments[0].angle, 0.0);

    Schedule e21 = training_preset("exp2-1");
    ASSERT_EQ(e21.segments.size(), 8u);
    const char* want21[] = {"+x", "+z", "-x", "-z", "-x", "+z", "+x", "-z"};
    for (int i = 0; i < 8; ++i) {
        EXPECT_EQ(e21.segments[i].label, want21[i]);
        EXPECT_EQ(e21.segments[i].amount, 1250);
    }
    EXPECT_EQ(e21.directions().size(), 4u);
    EXPECT_EQ(e21.direction_index(det::kPi), 2);

    Schedule e22 = parse_training_schedule("exp2-2");
    ASSERT_EQ(e22.segments.size(), 4u);
    EXPECT_EQ(e22.text(), "2500:+x,2500:+z,2500:-x,2500:-z");
}

TEST(Schedule, ReplayBySteps_AndBySeconds) {
    Schedule a = parse_replay_schedule("10:+x,10:+z");
    EXPECT_EQ(a.segments[0].unit, SegmentUnit::Steps);
    EXPECT_EQ(a.total(), 20);
    Schedule b = parse_replay_schedule("5s:+x,2.5s:+z");
    EXPECT_EQ(b.segments[1].unit, SegmentUnit::Seconds);
    EXPECT_EQ(b.segments[1].amount, 2.5);
    EXPECT_EQ(b.text(), "5s:+x,2.5s:+z");
}

TEST(Schedule, ScaledKeepsProportionsAndSum) {
    Schedule s = scaled_to(training_preset("exp2-1"), 1000);
    EXPECT_EQ(s.total(), 1000);
    for (const auto& seg : s.segments) EXPECT_EQ(seg.amount, 125);
    EXPECT_THROW(scaled_to(s, 0), InputError);
}

TEST(Schedule, BadInputNamesPositionAndToken) {
    std::string e = error_of("2500:+x,25x0:+z");
    EXPECT_NE(e.find("character 9"), std::string::npos) << e;
    EXPECT_NE(e.find("'25x0:+z'"), std::string::npos) << e;
    e = error_of("2500:+y");
    EXPECT_NE(e.find("unknown direction '+y'"), std::string::npos) << e;
    e = error_of("0:+x");
    EXPECT_NE(e.find("zero"), std::string::npos) << e;
    e = error_of("100:+x,");
    EXPECT_NE(e.find("empty segment"), std::string::npos) << e;
    e = error_of("100+x");
    EXPECT_NE(e.find("COUNT:DIRECTION"), std::string::npos) << e;
    e = error_of("2.5:+x");
    EXPECT_NE(e.find("whole number"), std::string::npos) << e;
    e = error_of("5s:+x");
    EXPECT_NE(e.find("not seconds"), std::string::npos) << e;
    e = error_of("5s:+x,10:+z", true);
    EXPECT_NE(e.find("mixes steps and seconds"), std::string::npos) << e;
    e = error_of("");
    EXPECT_NE(e.find("empty"), std::string::npos) << e;
    try {
        training_preset("exp3");
        FAIL();
    } catch (const InputError& ex) {
        std::string m = ex.what();
        EXPECT_NE(m.find("unknown preset 'exp3'"), std::string::npos) << m;
        EXPECT_NE(m.find("exp1, exp2-1, exp2-2"), std::string::npos) << m;
    }
}

// Counts and angles read the loaders' one number grammar (text_scan.hpp); blanks around a segment
// and around COUNT and DIRECTION are spaces and tabs, and (since text_scan.hpp) \v and \f.
TEST(Schedule, NumberGrammarAndBlanks) {
    EXPECT_EQ(parse_replay_schedule("1e3:+x").total(), 1000);
    EXPECT_EQ(parse_replay_schedule("+5:+x,5.:+z").total(), 10);
    EXPECT_EQ(parse_replay_schedule(".5s:+x").segments[0].amount, 0.5);
    EXPECT_EQ(parse_replay_schedule(std::string(" \t10\v:\f+x\t")).text(), "10:+x");
    EXPECT_EQ(parse_replay_schedule("10:1.5e1deg").segments[0].label, "15deg");
    for (const char* bad : {"0x10:+x", "inf:+x", "nan:+x", "1e999:+x", "+-5:+x", "5e:+x", "1.2.3:+x"}) {
        SCOPED_TRACE(bad);
        EXPECT_NE(error_of(bad, true).find("is not a number"), std::string::npos) << error_of(bad, true);
    }
    EXPECT_NE(error_of("10:0x1rad", true).find("'0x1rad' is not an angle in radians"), std::string::npos);
    EXPECT_NE(error_of("10:infdeg", true).find("'infdeg' is not an angle in degrees"), std::string::npos);
}
