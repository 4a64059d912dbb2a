// Discrete layer approach (eqs 1-7): the start condition, the closed-form emptying time against
// a GSL Brent root of the literal eq 3, the paper's trends (Figs. 3-5), eq 7 against the time
// derivative of eq 3, the stable forms against the literal equations, and the domain statuses.
#include <gsl/gsl_errno.h>
#include <gsl/gsl_roots.h>
#include <gtest/gtest.h>

#include <cmath>

#include "dosekit/flight/dla.hpp"
#include "dosekit/flight/fixed_point.hpp"
#include "vectors/reference.hpp"

using namespace dosekit::flight;

namespace {
constexpr double kPi = 3.14159265358979323846;

DlaConfig<double> config(double xi, double Q, double a, double alpha, double h = 0.001) {
  const auto c = dla_configure(DlaParams<double>{xi, Q, a, alpha, h});
  EXPECT_TRUE(c);
  return *c;
}

struct Case {
  double xi, Q, a, alpha, h;
};

/// y(t) = 0 of the literal eq 3 (with eqs 4-6), by GSL Brent.
double brent_root_of_literal_eq3(const Case& c) {
  gsl_function f;
  f.function = [](double t, void* ctx) {
    const Case& k = *static_cast<const Case*>(ctx);
    const double ta = std::tan(k.alpha / 2);
    const double h11 = std::sqrt(std::pow(k.xi * ta + k.a / 2 + k.h / 2 * ta, 2) - t * k.Q * ta);
    const double h12 = std::sqrt(std::pow(k.xi * ta + k.a / 2 - k.h / 2 * ta, 2) - t * k.Q * ta);
    const double h1 = (h11 - h12) / ta;
    return k.h / h1 * (k.xi + k.a / (2 * ta)) - k.a / (2 * ta);
  };
  f.params = const_cast<Case*>(&c);
  const double ta = std::tan(c.alpha / 2);
  const double lower = c.xi * ta + c.a / 2 - c.h / 2 * ta;
  gsl_root_fsolver* s = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
  gsl_root_fsolver_set(s, &f, 0.0, lower * lower / (c.Q * ta) * (1 - 1e-12));
  double root = 0;
  for (int i = 0; i < 200; ++i) {
    gsl_root_fsolver_iterate(s);
    root = gsl_root_fsolver_root(s);
    if (gsl_root_test_interval(gsl_root_fsolver_x_lower(s), gsl_root_fsolver_x_upper(s), 0,
                               1e-13) == GSL_SUCCESS) {
      break;
    }
  }
  gsl_root_fsolver_free(s);
  return root;
}
}  // namespace

TEST(Dla, LayerStartsAtXiWithItsOwnThickness) {
  const auto c = config(0.3, 0.003, 0.1, kPi / 3);
  const auto s = dla_state(c, 0.0);
  ASSERT_TRUE(s);
  EXPECT_NEAR(s->y_m, 0.3, 1e-15);  // eq 1: y = xi at t = t0
  EXPECT_NEAR(s->h1_m, 0.001, 1e-18);
  const double t30 = std::tan(kPi / 6), A = 0.3 * t30 + 0.05, B = 0.0005 * t30;
  EXPECT_NEAR(c.A_n * 0.1, A, 1e-16);
  EXPECT_NEAR(c.B_n * 0.1, B, 1e-18);
  EXPECT_NEAR(s->v_m_s, -0.003 / 4 * (1 / (A + B) + 1 / (A - B)), 1e-16);
}

TEST(Dla, PaperCaseEmptiesIn27Seconds) {
  // xi 0.3, a 0.1, alpha pi/3, h 1 mm, Q 0.003 (Figs. 2-5):
  // T = 0.3 (0.3 tan(pi/6) + 0.1) (1 - (0.001 tan(pi/6)/0.1)^2) / 0.003 = 27.3196...
  const double t30 = std::tan(kPi / 6);
  const double want = 0.3 * (0.3 * t30 + 0.1) * (1 - std::pow(0.001 * t30 / 0.1, 2)) / 0.003;
  EXPECT_NEAR(*dla_empty_time(config(0.3, 0.003, 0.1, kPi / 3)), want, 1e-12);
  EXPECT_NEAR(want, 27.3196, 1e-4);
}

TEST(Dla, ClosedFormEmptyingTimeIsTheBrentRootOfEq3) {
  const Case cases[] = {{0.3, 0.003, 0.1, kPi / 3, 0.001},
                        {0.2, 0.001, 0.1, kPi / 2, 0.001},
                        {0.1, 0.0005, 0.02, kPi / 6, 0.001},
                        {0.05, 0.01, 0.05, 2 * kPi / 3, 0.002},
                        {0.25, 0.0002, 0.08, kPi / 4, 0.0005}};
  for (const Case& k : cases) {
    const double closed = *dla_empty_time(config(k.xi, k.Q, k.a, k.alpha, k.h));
    EXPECT_NEAR(brent_root_of_literal_eq3(k) / closed, 1.0, 1e-9) << k.xi << " " << k.alpha;
    // Just before it the layer is still inside; just after it has exited.
    EXPECT_TRUE(dla_state(config(k.xi, k.Q, k.a, k.alpha, k.h), closed * (1 - 1e-9)));
    EXPECT_EQ(dla_state(config(k.xi, k.Q, k.a, k.alpha, k.h), closed * (1 + 1e-9)).error(),
              Status::layer_exited);
  }
}

TEST(Dla, EmptyingTimeFallsAsOneOverFlowRate) {  // Fig. 3
  for (const double xi : {0.2, 0.3}) {
    const double t1 = *dla_empty_time(config(xi, 0.001, 0.1, kPi / 3));
    for (const double k : {2.0, 3.0, 10.0}) {
      EXPECT_NEAR(*dla_empty_time(config(xi, 0.001 * k, 0.1, kPi / 3)) * k / t1, 1.0, 1e-14);
    }
  }
}

TEST(Dla, EmptyingTimeRisesWithHopperAngle) {  // Fig. 4
  for (const double xi : {0.2, 0.3}) {
    double prev = 0;
    for (double alpha = kPi / 6; alpha <= kPi / 2 + 1e-12; alpha += kPi / 36) {
      const double t = *dla_empty_time(config(xi, 0.003, 0.1, alpha));
      EXPECT_GT(t, prev) << alpha;
      prev = t;
    }
  }
}

TEST(Dla, SpeedIsLargestAtTheExit) {  // Fig. 5
  const auto c = config(0.3, 0.003, 0.1, kPi / 3);
  const double T = *dla_empty_time(c);
  double prev_speed = 0, prev_y = 1;
  for (int i = 0; i < 1000; ++i) {  // up to 0.999 T (at T itself rounding decides y = +-0)
    const auto s = dla_state(c, T * i / 1000.0);
    ASSERT_TRUE(s) << i;
    EXPECT_GT(-s->v_m_s, prev_speed);
    EXPECT_LT(s->y_m, prev_y);
    prev_speed = -s->v_m_s;
    prev_y = s->y_m;
  }
  EXPECT_LT(prev_y, 0.01 * 0.3);  // within 1 % of xi of the slit at 0.999 T
}

TEST(Dla, Eq7IsTheTimeDerivativeOfEq3) {
  const auto c = config(0.2, 0.002, 0.05, kPi / 3);
  const double T = *dla_empty_time(c);
  for (const double f : {0.0 + 1e-3, 0.2, 0.5, 0.8, 0.99}) {
    const double t = f * T, dt = 1e-4 * T;
    const double dydt = (dla_state(c, t + dt)->y_m - dla_state(c, t - dt)->y_m) / (2 * dt);
    EXPECT_NEAR(dydt / dla_state(c, t)->v_m_s, 1.0, 1e-6) << f;
  }
}

TEST(Dla, StableFormsEqualTheLiteralEquationsInLongDouble) {
  const Case cases[] = {{0.3, 0.003, 0.1, kPi / 3, 0.001},
                        {0.1, 0.0005, 0.02, kPi / 6, 0.001},
                        {0.05, 0.01, 0.05, 2 * kPi / 3, 0.002}};
  for (const Case& k : cases) {
    const auto c = config(k.xi, k.Q, k.a, k.alpha, k.h);
    const double T = *dla_empty_time(c);
    for (const double f : {0.0, 0.1, 0.5, 0.9, 0.999}) {
      const auto s = dla_state(c, f * T);
      const auto r = dosekit::ref::dla_literal(k.xi, k.Q, k.a, k.alpha, k.h, f * T);
      ASSERT_TRUE(s);
      ASSERT_EQ(r.status, dosekit::ref::RefStatus::ok);
      EXPECT_NEAR(s->y_m, static_cast<double>(r.y), 1e-13 * k.xi);
      EXPECT_NEAR(s->v_m_s / static_cast<double>(r.v), 1.0, 1e-12);
      EXPECT_NEAR(s->h1_m / static_cast<double>(r.h1), 1.0, 1e-12);
    }
  }
}

TEST(Dla, ReportsNamedStatusesOutsideTheDomain) {
  const auto c = config(0.3, 0.003, 0.1, kPi / 3);
  EXPECT_EQ(dla_state(c, 1e6).error(), Status::layer_exited);  // roots of eqs 5-6 not real
  EXPECT_EQ(dla_state(c, -1.0).error(), Status::invalid_parameter);
  EXPECT_EQ(dla_state(c, std::nan("")).error(), Status::invalid_parameter);
  EXPECT_EQ(dla_configure(DlaParams<double>{0.3, 0.003, 0.1, kPi, 0.001}).error(),
            Status::out_of_domain);
  EXPECT_EQ(dla_configure(DlaParams<double>{0.3, 0.0, 0.1, 1.0, 0.001}).error(),
            Status::invalid_parameter);
  EXPECT_EQ(dla_configure(DlaParams<double>{-0.3, 0.003, 0.1, 1.0, 0.001}).error(),
            Status::invalid_parameter);
  EXPECT_EQ(dla_configure(DlaParams<double>{0.3, 0.003, INFINITY, 1.0, 0.001}).error(),
            Status::invalid_parameter);
  // A thick layer high in a narrow slit cannot reach y = 0 with real roots (4AB >= a^2).
  const auto narrow = config(0.3, 0.003, 0.002, kPi / 3);
  EXPECT_EQ(dla_empty_time(narrow).error(), Status::out_of_domain);
}

TEST(Dla, Fix64TangentIsComputedInFixedPointAtConfiguration) {
  DlaParams<Fix64> p;
  p.alpha_rad = Fix64::from_double(kPi / 3);
  const auto c = dla_configure(p);
  ASSERT_TRUE(c);
  EXPECT_NEAR(c->tan_a1.to_double(), std::tan(kPi / 6), 2e-9);
  const auto T = dla_empty_time(*c);
  ASSERT_TRUE(T);
  EXPECT_NEAR(T->to_double() / *dla_empty_time(config(0.3, 0.003, 0.1, kPi / 3)), 1.0, 1e-6);
}
