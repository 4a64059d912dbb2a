// FlowTable: PCHIP interpolation of ground tables in fixed memory. Hand cases, the no-overshoot
// property on adversarial data (with a control showing that the data makes a non-monotone
// spline overshoot), clamping, validation, the sqrt(g) law, Fix64, and the generated header.
#include "dosekit/flight/flow_table.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <vector>

#include "dosekit/flight/flow_prior.hpp"
#include "dosekit/flight/generated/example_flow_table.hpp"
#include "dosekit/flight/units.hpp"

namespace {

using namespace dosekit::flight;

TEST(FlowTable, TwoPointsInterpolateAlongTheStraightLine) {
  FlowTable<double, 4> t;
  const double g[] = {1.0, 3.0}, r[] = {0.01, 0.03};
  ASSERT_EQ(t.configure(g, r), Status::ok);
  EXPECT_DOUBLE_EQ(t.eval(2.0).value, 0.02);
  EXPECT_DOUBLE_EQ(t.eval(1.5).value, 0.015);
  EXPECT_EQ(t.eval(2.0).status, Status::ok);
}

TEST(FlowTable, NodesAreReproducedAndAFlatStretchStaysFlat) {
  // Hand case: 0, 1, 1, 2 at g = 1..4. PCHIP gives zero slope at both ends of the flat
  // stretch (a secant of 0 next to it), so the middle interval is exactly 1 everywhere.
  FlowTable<double, 8> t;
  const double g[] = {1, 2, 3, 4}, r[] = {0, 1, 1, 2};
  ASSERT_EQ(t.configure(g, r), Status::ok);
  for (int i = 0; i < 4; ++i) EXPECT_DOUBLE_EQ(t.eval(g[i]).value, r[i]);
  for (double x = 2.0; x <= 3.0; x += 0.05) EXPECT_DOUBLE_EQ(t.eval(x).value, 1.0) << x;
}

TEST(FlowTable, ThreePointSlopesMatchTheFritschCarlsonFormulaByHand) {
  // g = 0, 1, 3 ; r = 0, 1, 2: secants 1 and 0.5, h = 1, 2. Interior slope (weighted harmonic
  // mean): w1 = 2*2+1 = 5, w2 = 2+2*1 = 4, d1 = 9 / (5/1 + 4/0.5) = 9/13. End slope at g=0:
  // ((2*1+2)*1 - 1*0.5)/3 = 3.5/3. At g = 0.5 the Hermite cubic gives
  // 0.5*0 + 0.125*(3.5/3) + 0.5*1 - 0.125*(9/13) (h00=0.5, h10=0.125, h01=0.5, h11=-0.125).
  FlowTable<double, 4> t;
  const double g[] = {1e-9, 1, 3}, r[] = {0, 1, 2};
  ASSERT_EQ(t.configure(g, r), Status::ok);
  const double expect = 0.125 * (3.5 / 3.0) + 0.5 - 0.125 * (9.0 / 13.0);
  EXPECT_NEAR(t.eval(0.5).value, expect, 1e-8);
}

// Independent control: Catmull-Rom slopes (central differences) on the same data.
double catmull_rom(const std::vector<double>& x, const std::vector<double>& y, double q) {
  std::size_t k = 0;
  while (k + 2 < x.size() && q >= x[k + 1]) ++k;
  auto slope = [&](std::size_t i) {
    if (i == 0) return (y[1] - y[0]) / (x[1] - x[0]);
    if (i + 1 == x.size()) return (y[i] - y[i - 1]) / (x[i] - x[i - 1]);
    return (y[i + 1] - y[i - 1]) / (x[i + 1] - x[i - 1]);
  };
  const double h = x[k + 1] - x[k], s = (q - x[k]) / h;
  return (2 * s * s * s - 3 * s * s + 1) * y[k] + (s * s * s - 2 * s * s + s) * h * slope(k) +
         (-2 * s * s * s + 3 * s * s) * y[k + 1] + (s * s * s - s * s) * h * slope(k + 1);
}

TEST(FlowTable, NeverOvershootsBetweenNodesOnAdversarialData) {
  // Random tables with steps, plateaus and reversals (what a noisy DEM sweep can produce).
  // Dense sampling: every value lies between its two neighbouring nodes (to 8 ulps of
  // rounding), and where the data is monotone the interpolant is monotone. The control shows
  // that a spline without the Fritsch-Carlson limiter overshoots on the same tables, so the
  // assertions have teeth: with central-difference slopes this test fails.
  std::mt19937 rng(64);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int control_overshoots = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const std::size_t n = 3 + rng() % 62;
    std::vector<double> x(n), y(n);
    double gx = 0.1;
    for (std::size_t i = 0; i < n; ++i) {
      gx += 0.01 + u(rng) * (u(rng) < 0.2 ? 5.0 : 0.5);
      x[i] = gx;
      y[i] = u(rng) < 0.3 ? (i ? y[i - 1] : 0.0) : u(rng) * (u(rng) < 0.2 ? 1.0 : 0.05);
    }
    if (trial % 2 == 0) std::sort(y.begin(), y.end());  // half the tables monotone
    FlowTable<double> t;
    ASSERT_EQ(t.configure(x, y), Status::ok);
    for (std::size_t k = 0; k + 1 < n; ++k) {
      const double lo = std::min(y[k], y[k + 1]), hi = std::max(y[k], y[k + 1]);
      const double tol = 8 * std::numeric_limits<double>::epsilon() * std::max(1.0, hi);
      double prev = y[k];
      bool control_out = false;
      for (int j = 1; j < 64; ++j) {
        const double q = x[k] + (x[k + 1] - x[k]) * j / 64.0;
        const double v = t.eval(q).value;
        ASSERT_GE(v, lo - tol) << "trial " << trial << " interval " << k;
        ASSERT_LE(v, hi + tol) << "trial " << trial << " interval " << k;
        if (trial % 2 == 0) {
          ASSERT_GE(v, prev - tol) << "monotone data, trial " << trial;
        }
        prev = v;
        const double c = catmull_rom(x, y, q);
        control_out = control_out || c < lo - 1e-9 || c > hi + 1e-9;
      }
      control_overshoots += control_out ? 1 : 0;
    }
  }
  EXPECT_GT(control_overshoots, 100);
}

TEST(FlowTable, ClampsOutsideTheTableWithAStatus) {
  FlowTable<float, 8> t;
  const double g[] = {1.0, 2.0, 4.0}, r[] = {0.01, 0.02, 0.03};
  ASSERT_EQ(t.configure(g, r), Status::ok);
  auto below = t.eval(0.5f);
  EXPECT_EQ(below.status, Status::out_of_domain);
  EXPECT_FLOAT_EQ(below.value, 0.01f);
  auto above = t.eval(100.0f);
  EXPECT_EQ(above.status, Status::out_of_domain);
  EXPECT_FLOAT_EQ(above.value, 0.03f);
  EXPECT_EQ(t.eval(4.0f).status, Status::ok);  // the end node itself is inside
  EXPECT_EQ(t.eval(std::numeric_limits<float>::quiet_NaN()).status, Status::invalid_parameter);
}

TEST(FlowTable, ConfigureRejectsTablesTheFlightSideCannotTrust) {
  FlowTable<double, 4> t;
  const double g_ok[] = {1, 2, 3}, r_ok[] = {1, 2, 3};
  const double g_unsorted[] = {1, 3, 2}, g_dup[] = {1, 2, 2}, g_zero[] = {0, 1, 2};
  const double r_neg[] = {1, -2, 3}, r_nan[] = {1, std::nan(""), 3};
  EXPECT_EQ(t.configure(g_unsorted, r_ok), Status::invalid_parameter);
  EXPECT_EQ(t.configure(g_dup, r_ok), Status::invalid_parameter);
  EXPECT_EQ(t.configure(g_zero, r_ok), Status::invalid_parameter);
  EXPECT_EQ(t.configure(g_ok, r_neg), Status::invalid_parameter);
  EXPECT_EQ(t.configure(g_ok, r_nan), Status::invalid_parameter);
  EXPECT_EQ(t.configure(std::span(g_ok).first(1), std::span(r_ok).first(1)),
            Status::invalid_parameter);
  EXPECT_EQ(t.configure(g_ok, std::span(r_ok).first(2)), Status::invalid_parameter);
  const double g5[] = {1, 2, 3, 4, 5}, r5[] = {1, 2, 3, 4, 5};
  EXPECT_EQ(t.configure(g5, r5), Status::capacity_exceeded);
  EXPECT_FALSE(t.configured());
  EXPECT_EQ(t.eval(2.0).status, Status::invalid_parameter);  // unconfigured table
  EXPECT_EQ(t.configure(g_ok, r_ok), Status::ok);
}

TEST(FlowTable, InterpolatesTheSquareRootLawWithinHalfAPercentOnTheExampleGrid) {
  // The example table samples rate = 0.039 sqrt(g/g0) at 9 levels 0.05..3 g0. Midway between
  // nodes PCHIP must stay within 0.5 % of the law (measured worst: printed below).
  namespace ex = generated::example;
  FlowTable<double> t;
  ASSERT_EQ(t.configure(ex::kGravity_m_s2, ex::kMassRate_kg_s), Status::ok);
  double worst = 0;
  for (double g = ex::kGravity_m_s2.front(); g <= ex::kGravity_m_s2.back(); g += 0.01) {
    const double law = 0.039 * std::sqrt(g / kG0);
    worst = std::max(worst, std::abs(t.eval(g).value - law) / law);
  }
  std::printf("worst relative deviation of PCHIP from the sqrt law: %.3e\n", worst);
  EXPECT_LT(worst, 5e-3);
}

TEST(FlowTable, GeneratedHeaderConfiguresAndReproducesItsNodes) {
  namespace ex = generated::example;
  static_assert(ex::kPoints == 9);
  FlowTable<float> t;
  ASSERT_EQ(t.configure(ex::kGravity_m_s2, ex::kMassRate_kg_s), Status::ok);
  for (std::size_t i = 0; i < ex::kPoints; ++i) {
    EXPECT_FLOAT_EQ(t.eval(static_cast<float>(ex::kGravity_m_s2[i])).value,
                    static_cast<float>(ex::kMassRate_kg_s[i]));
  }
  EXPECT_STREQ(ex::kSourceName, "example_table.csv");
}

TEST(FlowTable, Fix64AgreesWithDoubleAcrossTheExampleTable) {
  namespace ex = generated::example;
  FlowTable<double> td;
  FlowTable<Fix64> tf;
  ASSERT_EQ(td.configure(ex::kGravity_m_s2, ex::kMassRate_kg_s), Status::ok);
  ASSERT_EQ(tf.configure(ex::kGravity_m_s2, ex::kMassRate_kg_s), Status::ok);
  double worst = 0;
  for (double g = 0.3; g <= 31.0; g += 0.05) {
    const auto a = td.eval(g);
    const auto b = tf.eval(Fix64::from_double(g));
    ASSERT_EQ(a.status, b.status) << g;
    worst = std::max(worst, std::abs(b.value.to_double() - a.value) / a.value);
  }
  std::printf("worst relative Fix64 vs double difference: %.3e\n", worst);
  EXPECT_LT(worst, 1e-6);
}

TEST(FlowPrior, ATableViewWithARepeatedOrDecreasingGravityIsRefused) {
  const double y[] = {0.01, 0.02, 0.03}, d[] = {0.01, 0.01, 0.01};
  const double g_ok[] = {1.0, 2.0, 3.0}, g_dup[] = {1.0, 2.0, 2.0}, g_down[] = {1.0, 3.0, 2.0};
  const double g_nan[] = {1.0, std::nan(""), 3.0};
  auto view = [&](const double* g) {
    return FlowTableView<double>{std::span(g, 3), std::span(y), std::span(d)};
  };
  EXPECT_TRUE(FlowPrior<double>::table(view(g_ok)).has_value());
  for (const double* g : {g_dup, g_down, g_nan}) {
    const auto p = FlowPrior<double>::table(view(g));
    ASSERT_FALSE(p.has_value()) << g[1] << " " << g[2];
    EXPECT_EQ(p.error(), Status::invalid_parameter);
  }
}

TEST(FlowPrior, SquareRootLawAndTablePriorsAgreeAtTheNodes) {
  namespace ex = generated::example;
  FlowTable<double> t;
  ASSERT_EQ(t.configure(ex::kGravity_m_s2, ex::kMassRate_kg_s), Status::ok);
  auto law = FlowPrior<double>::sqrt_law(0.039, kG0).value();
  auto tab = FlowPrior<double>::table(t.view()).value();
  for (std::size_t i = 0; i < ex::kPoints; ++i) {
    EXPECT_NEAR(law.rate_kg_s(ex::kGravity_m_s2[i]).value,
                tab.rate_kg_s(ex::kGravity_m_s2[i]).value, 1e-15);
  }
  EXPECT_DOUBLE_EQ(law.rate_kg_s(kG0 * 4).value, 0.078);  // sqrt(4) = 2, by hand
  EXPECT_EQ(law.rate_kg_s(-1.0).status, Status::out_of_domain);
  EXPECT_EQ(law.rate_kg_s(-1.0).value, 0.0);
  EXPECT_EQ(tab.rate_kg_s(100.0).status, Status::out_of_domain);
  EXPECT_FALSE(FlowPrior<double>::table(FlowTableView<double>{}).has_value());
  auto fx = FlowPrior<Fix64>::sqrt_law(Fix64::from_double(0.039), Fix64::from_double(kG0)).value();
  EXPECT_NEAR(fx.rate_kg_s(Fix64::from_double(3.71)).value.to_double(),
              0.039 * std::sqrt(3.71 / kG0), 1e-8);
}

TEST(FlowTableView, ARepeatedOrDecreasingGIsRefused) {
  // A view built by hand (not through FlowTable::configure) over three nodes: strictly
  // increasing g is accepted; a repeated or a decreasing g, or a NaN, is invalid_parameter,
  // and FlowPrior::table refuses such a view with that status.
  const std::array<double, 3> y{0.01, 0.02, 0.03}, d{0.001, 0.001, 0.001};
  auto view = [&](const std::array<double, 3>& x) {
    return FlowTableView<double>{std::span<const double>(x), std::span<const double>(y),
                                 std::span<const double>(d)};
  };
  const std::array<double, 3> good{1.0, 2.0, 3.0}, repeated{1.0, 2.0, 2.0},
      decreasing{1.0, 3.0, 2.0}, nan{1.0, std::nan(""), 3.0};
  EXPECT_EQ(view(good).check(), Status::ok);
  EXPECT_TRUE(FlowPrior<double>::table(view(good)).has_value());
  for (const auto* x : {&repeated, &decreasing, &nan}) {
    EXPECT_EQ(view(*x).check(), Status::invalid_parameter);
    const auto p = FlowPrior<double>::table(view(*x));
    ASSERT_FALSE(p.has_value());
    EXPECT_EQ(p.error(), Status::invalid_parameter);
  }
  const std::array<double, 2> short_y{0.01, 0.02};
  EXPECT_EQ((FlowTableView<double>{std::span<const double>(good), std::span<const double>(short_y),
                                   std::span<const double>(d)})
                .check(),
            Status::invalid_parameter);
}

}  // namespace
