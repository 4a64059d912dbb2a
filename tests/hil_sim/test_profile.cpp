// Gravity profiles: CSV loading (validation with line numbers), interpolation, built-ins.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "dosekit/hil/profile.hpp"

using dosekit::hil::GravityProfile;
using dosekit::hil::kG0;
using dosekit::hil::ProfileError;

namespace {
std::string error_of(const std::string& text) {
  try {
    (void)GravityProfile::from_csv_text(text, "p.csv");
  } catch (const ProfileError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Profile, InterpolatesLinearlyBetweenCsvPointsAndHoldsAtTheEnds) {
  const auto p = GravityProfile::from_csv_text("t_s,g_m_s2\n0,1\n2,3\n4,3\n", "p.csv");
  EXPECT_DOUBLE_EQ(p.at(1.0).g_m_s2, 2.0);
  EXPECT_DOUBLE_EQ(p.at(0.5).g_m_s2, 1.5);
  EXPECT_DOUBLE_EQ(p.at(3.0).g_m_s2, 3.0);
  EXPECT_DOUBLE_EQ(p.at(-1.0).g_m_s2, 1.0);
  EXPECT_DOUBLE_EQ(p.at(10.0).g_m_s2, 3.0);
  EXPECT_DOUBLE_EQ(p.duration_s(), 4.0);
  // Queries out of order still find the right segment (the hint is only a hint).
  EXPECT_DOUBLE_EQ(p.at(3.5).g_m_s2, 3.0);
  EXPECT_DOUBLE_EQ(p.at(0.25).g_m_s2, 1.25);
}

TEST(Profile, ReadsOptionalLateralColumnsCommentsAndBlankLines) {
  const auto p = GravityProfile::from_csv_text(
      "# tilt test\nt_s,g_m_s2,gx,gy\n\n0,9,1,-1\n1,9,3,1\n", "p.csv");
  EXPECT_DOUBLE_EQ(p.at(0.5).gx_m_s2, 2.0);
  EXPECT_DOUBLE_EQ(p.at(0.5).gy_m_s2, 0.0);
}

TEST(Profile, RejectsBadCsvNamingTheLine) {
  EXPECT_NE(error_of("t_s,g_m_s2\n0,1\n1,2\n1,3\n").find("p.csv:4"), std::string::npos);
  EXPECT_NE(error_of("t_s,g_m_s2\n0,1\n1,nan\n").find("p.csv:3"), std::string::npos);
  EXPECT_NE(error_of("t_s,g_m_s2\n0,1\n1,2,3\n").find("p.csv:3: expected 2 columns"),
            std::string::npos);
  EXPECT_NE(error_of("t_s,g_m_s2\n0,abc\n1,2\n").find("column g_m_s2"), std::string::npos);
  EXPECT_NE(error_of("time,g\n0,1\n1,2\n").find("p.csv:1: expected the header"), std::string::npos);
  EXPECT_NE(error_of("t_s,g_m_s2\n0,1\n").find("at least two"), std::string::npos);
  EXPECT_NE(error_of("").find("empty"), std::string::npos);
  EXPECT_NE(error_of("t_s,g_m_s2\n0,1\n1,1e999\n").find("p.csv:3"), std::string::npos);
}

TEST(Profile, ParabolaHasPullUpLowGAndPullOutPhasesAtTheFlownLevels) {
  struct Case {
    const char* name;
    double low_g0;
    double low_s;
  };
  for (const Case c : {Case{"parabolic-zero", 0.0, 22.0}, Case{"parabolic-moon", 0.16, 25.0},
                       Case{"parabolic-mars", 0.38, 32.0}}) {
    SCOPED_TRACE(c.name);
    const auto p = GravityProfile::builtin(c.name);
    EXPECT_DOUBLE_EQ(p.at(10.0).g_m_s2, kG0);        // level flight
    EXPECT_DOUBLE_EQ(p.at(30.0).g_m_s2, 1.8 * kG0);  // pull-up
    // Low-g phase: from 43 s for low_s seconds.
    EXPECT_DOUBLE_EQ(p.at(43.0 + 0.5 * c.low_s).g_m_s2, c.low_g0 * kG0);
    double low_time = 0.0;
    for (double t = 0.0; t < p.end_s(); t += 0.01) {
      if (std::fabs(p.at(t).g_m_s2 - c.low_g0 * kG0) < 1e-9) low_time += 0.01;
    }
    EXPECT_NEAR(low_time, c.low_s, 0.02);
    EXPECT_DOUBLE_EQ(p.at(43.0 + c.low_s + 10.0).g_m_s2, 1.8 * kG0);  // pull-out
    EXPECT_DOUBLE_EQ(p.at(p.end_s()).g_m_s2, kG0);
  }
}

TEST(Profile, SurfaceProfilesAreTiltedAndMarsVibrates) {
  const auto mars = GravityProfile::builtin("mars-surface");
  const auto moon = GravityProfile::builtin("moon-surface");
  // Moon: constant 5 degree tilt: axial^2 + lateral^2 = g^2, lateral = g sin 5 deg.
  const auto m = moon.at(33.3);
  EXPECT_NEAR(std::hypot(m.g_m_s2, m.gx_m_s2), 1.625, 1e-12);
  EXPECT_NEAR(m.gx_m_s2, 1.625 * std::sin(5.0 * std::numbers::pi / 180.0), 1e-12);
  // Mars at t = 0: tilt 8 deg, vibration phase 0.
  EXPECT_NEAR(mars.at(0.0).g_m_s2, 3.721 * std::cos(8.0 * std::numbers::pi / 180.0), 1e-12);
  double lo = 1e9, hi = -1e9;
  for (double t = 0.0; t < 1.0; t += 0.01) {
    lo = std::min(lo, mars.at(t).g_m_s2);
    hi = std::max(hi, mars.at(t).g_m_s2);
  }
  EXPECT_GT(hi - lo, 0.5);  // +-0.3 m/s^2 vibration at 4 Hz
  EXPECT_LT(hi - lo, 0.7);
}

TEST(Profile, Fig11IsLunarThenTwoG) {
  const auto p = GravityProfile::builtin("fig11");
  EXPECT_DOUBLE_EQ(p.at(15.0).g_m_s2, kG0 / 6.0);
  EXPECT_DOUBLE_EQ(p.at(45.0).g_m_s2, 2.0 * kG0);
}

TEST(Profile, UnknownBuiltinListsTheNames) {
  try {
    (void)GravityProfile::builtin("venus");
    FAIL() << "no error";
  } catch (const ProfileError& e) {
    EXPECT_NE(std::string(e.what()).find("venus"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("parabolic-moon"), std::string::npos);
  }
}
