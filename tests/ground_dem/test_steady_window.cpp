// The steady window (find_steady_window): a discharge at a constant rate gives the whole span
// after the transient and its exact rate; a rate that falls is not steady over the span;
// too few grains or a bed too shallow give no window and say why.
#include <gtest/gtest.h>

#include <cmath>
#include <utility>
#include <vector>

#include "dosekit/dem/case/steady_fit.hpp"

namespace dem = dosekit::dem;

namespace {

constexpr double kGrain = 1.5e-6;  // kg

// One grain leaves at each time of `times` (s): the cumulative curve (t, mass).
std::vector<std::pair<double, double>> curve_of(const std::vector<double>& times) {
  std::vector<std::pair<double, double>> c;
  double m = 0.0;
  for (double t : times) c.emplace_back(t, m += kGrain);
  return c;
}

// Grains at a rate rate(t) (grains/s) from 0 to t_end: the k-th leaves where the integral of
// the rate reaches k.
template <class Rate>
std::vector<double> times_at(Rate rate, double t_end) {
  std::vector<double> t;
  double n = 0.0;
  const double dt = 1e-5;
  for (double x = 0.0; x < t_end; x += dt) {
    n += rate(x) * dt;
    while (n >= static_cast<double>(t.size() + 1)) t.push_back(x);
  }
  return t;
}

dem::SteadyOptions options(double from, double to = INFINITY) {
  dem::SteadyOptions o;
  o.t_from_s = from;
  o.t_to_s = to;
  o.grain_mass_kg = kGrain;
  return o;
}

TEST(SteadyWindow, AConstantRateIsSteadyOverTheWholeSpanAfterTheTransient) {
  // 4000 grains/s for 1 s, evenly spaced.
  std::vector<double> t;
  for (int k = 1; k <= 4000; ++k) t.push_back(k / 4000.0);
  const dem::SteadySearch s = dem::find_steady_window(curve_of(t), options(0.2));
  ASSERT_TRUE(s.window) << s.reason;
  EXPECT_TRUE(s.reason.empty());
  EXPECT_NEAR(s.window->t_start_s, 0.2, 1e-12);
  EXPECT_NEAR(s.window->t_end_s, 1.0, 1e-12);
  EXPECT_NEAR(s.window->mass_rate_kg_s, 4000.0 * kGrain, 4000.0 * kGrain * 2e-3);
  EXPECT_NEAR(s.window->grains, 3200.0, 2.0);
  EXPECT_LT(std::abs(s.window->trend_rel), 1e-2);
  EXPECT_LT(s.window->mass_rate_ci95_kg_s, 0.01 * s.window->mass_rate_kg_s);
}

TEST(SteadyWindow, ARateThatFallsByAThirdIsNotSteadyOverTheSpan) {
  // Constant 4000 grains/s up to 0.5 s, then falling linearly to 2700/s at 1 s.
  auto rate = [](double x) { return x < 0.5 ? 4000.0 : 4000.0 - 2600.0 * (x - 0.5); };
  const dem::SteadySearch s = dem::find_steady_window(curve_of(times_at(rate, 1.0)), options(0.1));
  ASSERT_TRUE(s.window) << s.reason;
  // The window stays in the constant part (up to a bin or so into the decline).
  EXPECT_LT(s.window->t_end_s, 0.62);
  EXPECT_NEAR(s.window->mass_rate_kg_s, 4000.0 * kGrain, 4000.0 * kGrain * 0.02);
  // The same decline over the whole record: no long window qualifies, and a short one that
  // does reports its trend.
  auto falling = [](double x) { return 4000.0 - 2600.0 * x; };
  const dem::SteadySearch f =
      dem::find_steady_window(curve_of(times_at(falling, 1.0)), options(0.0));
  if (f.window) {
    EXPECT_LT(f.window->t_end_s - f.window->t_start_s, 0.2);
    EXPECT_LT(f.window->trend_rel, 0.0);  // falling
  }
  // A record that only falls, by a third in each bin's time: every window has a trend.
  auto steep = [](double x) { return 4000.0 * std::exp(-8.0 * x); };
  const dem::SteadySearch g = dem::find_steady_window(curve_of(times_at(steep, 0.4)), options(0.0));
  EXPECT_FALSE(g.window);
  EXPECT_NE(g.reason.find("trend"), std::string::npos) << g.reason;
}

TEST(SteadyWindow, TooFewGrainsOrAShallowBedGiveNoWindowAndSayWhy) {
  std::vector<double> t;
  for (int k = 1; k <= 150; ++k) t.push_back(k / 1000.0);
  const dem::SteadySearch few = dem::find_steady_window(curve_of(t), options(0.01));
  EXPECT_FALSE(few.window);
  EXPECT_NE(few.reason.find("grains left"), std::string::npos) << few.reason;

  const dem::SteadySearch shallow = dem::find_steady_window(curve_of(t), options(0.05, 0.02));
  EXPECT_FALSE(shallow.window);
  EXPECT_NE(shallow.reason.find("2 D deep"), std::string::npos) << shallow.reason;

  EXPECT_NE(dem::find_steady_window({}, options(0.0)).reason.find("no grain"), std::string::npos);
}

}  // namespace
