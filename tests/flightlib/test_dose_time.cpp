// Dosing time under a gravity profile: hand-solvable constant and ramp profiles, a GSL
// quadrature + Brent cross-check over multi-segment profiles, zero-g stretches, validation.
#include <gsl/gsl_errno.h>
#include <gsl/gsl_integration.h>
#include <gsl/gsl_roots.h>
#include <gtest/gtest.h>

#include <cmath>

#include "dosekit/flight/dose_time.hpp"
#include "dosekit/flight/fixed_point.hpp"

using namespace dosekit::flight;

namespace {
template <std::size_t N>
GravityProfile<double, N> profile(std::initializer_list<std::pair<double, double>> pts) {
  GravityProfile<double, N> p;
  for (const auto& [t, g] : pts) EXPECT_EQ(p.push_back(t, g), Status::ok);
  return p;
}

struct GslCase {
  GravityProfileView<double> view;
  SqrtGravityRate<double> rate;
  double t_start, mass;
};

/// Delivered mass from t_start to t by GSL QAG of rate(g(t)), split at the profile points.
double gsl_mass(const GslCase& c, double t) {
  gsl_integration_workspace* w = gsl_integration_workspace_alloc(200);
  gsl_function f;
  f.function = [](double s, void* ctx) {
    const GslCase& k = *static_cast<const GslCase*>(ctx);
    return k.rate.rate_ref_kg_s * std::sqrt(profile_g_at(k.view, s) / k.rate.g_ref_m_s2);
  };
  f.params = const_cast<GslCase*>(&c);
  double total = 0, a = c.t_start;
  for (std::size_t i = 0; i <= c.view.t_s.size(); ++i) {
    const double b = i < c.view.t_s.size() ? std::min(c.view.t_s[i], t) : t;
    if (b > a) {
      double r = 0, err = 0;
      gsl_integration_qag(&f, a, b, 1e-16, 1e-12, 200, GSL_INTEG_GAUSS61, w, &r, &err);
      total += r;
      a = b;
    }
  }
  gsl_integration_workspace_free(w);
  return total;
}

double gsl_dose_time(const GslCase& c, double t_hi) {
  gsl_function f;
  f.function = [](double t, void* ctx) {
    const GslCase& k = *static_cast<const GslCase*>(ctx);
    return gsl_mass(k, t) - k.mass;
  };
  f.params = const_cast<GslCase*>(&c);
  gsl_root_fsolver* s = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
  gsl_root_fsolver_set(s, &f, c.t_start, t_hi);
  double root = 0;
  for (int i = 0; i < 200; ++i) {
    gsl_root_fsolver_iterate(s);
    root = gsl_root_fsolver_root(s);
    if (gsl_root_test_interval(gsl_root_fsolver_x_lower(s), gsl_root_fsolver_x_upper(s), 1e-12,
                               0) == GSL_SUCCESS) {
      break;
    }
  }
  gsl_root_fsolver_free(s);
  return root;
}
}  // namespace

TEST(DoseTime, ConstantGravityIsMassOverRate) {
  const auto p = profile<2>({{0.0, 3.71}});
  const SqrtGravityRate<double> rate{0.01, 9.81};  // 10 g/s at Earth gravity
  const double r = 0.01 * std::sqrt(3.71 / 9.81);
  EXPECT_NEAR(*time_to_deliver(p.view(), rate, 0.05, 2.0), 2.0 + 0.05 / r, 1e-12);
  EXPECT_NEAR(*time_to_deliver(p.view(), rate, 0.05, -3.0), -3.0 + 0.05 / r, 1e-12);
}

TEST(DoseTime, LinearRampFromZeroHasTheThreeHalvesLaw) {
  // g = s t: M(t) = c (2/3) sqrt(s) t^{3/2}, c = r_ref / sqrt(g_ref) -> t = (3 M / (2 c sqrt
  // s))^{2/3}.
  const double s = 0.2;
  const auto p = profile<2>({{0.0, 0.0}, {100.0, 20.0}});
  const SqrtGravityRate<double> rate{0.004, 4.0};
  const double c = 0.004 / 2.0, M = 0.03;
  const double want = std::pow(3 * M / (2 * c * std::sqrt(s)), 2.0 / 3.0);
  EXPECT_NEAR(*time_to_deliver(p.view(), rate, M, 0.0), want, 1e-12 * want);
}

TEST(DoseTime, AgreesWithGslQuadratureAndBrentOnMultiSegmentProfiles) {
  // A parabolic-flight-like profile: 1 g, 1.8 g pull-up, 0.16 g, 1.8 g, 1 g.
  const auto p =
      profile<8>({{0, 9.81}, {20, 17.7}, {40, 1.57}, {62, 1.57}, {80, 17.7}, {100, 9.81}});
  const SqrtGravityRate<double> rate{0.002, 9.81};
  for (const double t0 : {-5.0, 0.0, 13.0, 41.0}) {
    for (const double M : {0.001, 0.05, 0.1, 0.25}) {
      const GslCase c{p.view(), rate, t0, M};
      const double got = *time_to_deliver(p.view(), rate, M, t0);
      EXPECT_NEAR(got, gsl_dose_time(c, 400.0), 1e-8 * (got - t0)) << t0 << " " << M;
    }
  }
}

TEST(DoseTime, ZeroGravityStretchPausesTheFlow) {
  const auto p = profile<4>({{0, 9.81}, {10, 9.81}, {10.5, 0.0}, {30, 0.0}});
  const SqrtGravityRate<double> rate{0.001, 9.81};
  // 5 g at 1 g/s: done at 5 s, before the zero-g stretch.
  EXPECT_NEAR(*time_to_deliver(p.view(), rate, 0.005, 0.0), 5.0, 1e-12);
  // The ramp 10 -> 10.5 s delivers (2/3) 0.5 s worth; beyond that the mass is never reached.
  const double ramp = 0.001 * 0.5 * 2.0 / 3.0;
  EXPECT_NEAR(*time_to_deliver(p.view(), rate, 0.010 + ramp * 0.999999, 0.0), 10.5, 1e-3);
  EXPECT_EQ(time_to_deliver(p.view(), rate, 0.011, 0.0).error(), Status::out_of_domain);
  // Flow resumes when gravity returns.
  const auto q = profile<4>({{0, 9.81}, {10, 0.0}, {20, 0.0}, {21, 9.81}});
  const double t = *time_to_deliver(q.view(), rate, 0.02, 0.0);
  const double before = 0.001 * 10 * 2.0 / 3.0 + 0.001 * 1 * 2.0 / 3.0;  // ramps down and up
  EXPECT_NEAR(t, 21.0 + (0.02 - before) / 0.001, 1e-9);
}

TEST(DoseTime, ProfileValidationAndCapacity) {
  GravityProfile<double, 2> p;
  EXPECT_EQ(p.push_back(0.0, -1.0), Status::invalid_parameter);
  EXPECT_EQ(p.push_back(0.0, NAN), Status::invalid_parameter);
  EXPECT_EQ(p.push_back(INFINITY, 1.0), Status::invalid_parameter);
  EXPECT_EQ(p.push_back(1.0, 1.0), Status::ok);
  EXPECT_EQ(p.push_back(1.0, 2.0), Status::invalid_parameter);  // not after the previous point
  EXPECT_EQ(p.push_back(0.5, 2.0), Status::invalid_parameter);
  EXPECT_EQ(p.push_back(2.0, 2.0), Status::ok);
  EXPECT_EQ(p.push_back(3.0, 2.0), Status::capacity_exceeded);
  EXPECT_EQ(p.size(), 2u);
  EXPECT_DOUBLE_EQ(profile_g_at(p.view(), 1.5), 1.5);
  EXPECT_DOUBLE_EQ(profile_g_at(p.view(), -7.0), 1.0);  // held before the first point
  EXPECT_DOUBLE_EQ(profile_g_at(p.view(), 70.0), 2.0);  // held after the last point
  const SqrtGravityRate<double> rate{0.001, 9.81};
  EXPECT_EQ(time_to_deliver(GravityProfile<double, 2>{}.view(), rate, 0.1, 0.0).error(),
            Status::invalid_parameter);  // empty profile
  EXPECT_EQ(time_to_deliver(p.view(), rate, 0.0, 0.0).error(), Status::invalid_parameter);
  EXPECT_EQ(time_to_deliver(p.view(), SqrtGravityRate<double>{0.0, 9.81}, 0.1, 0.0).error(),
            Status::invalid_parameter);
  const double bad_t[] = {0.0, 0.0};
  const double bad_g[] = {1.0, 1.0};
  EXPECT_EQ(time_to_deliver(GravityProfileView<double>{bad_t, bad_g}, rate, 0.1, 0.0).error(),
            Status::invalid_parameter);  // a view with unsorted times
}

TEST(DoseTime, RateModelsComeFromKiryaAndBeverlooAtTheirOwnGravity) {
  KiryaParams<double> k;
  k.g_m_s2 = 3.71;
  const Material<double> m{2900.0, 0.36};
  const auto kr = kirya_rate_model(k, 0.01, m);
  ASSERT_TRUE(kr);
  EXPECT_EQ(kr->g_ref_m_s2, 3.71);
  EXPECT_EQ(kr->rate_ref_kg_s, kirya_orifice_rate(k, 0.01, m)->mass_rate_kg_s);
  BeverlooParams<double> b;
  b.shape = OrificeShape::square;
  const auto br = beverloo_rate_model(b, m);
  ASSERT_TRUE(br);
  EXPECT_EQ(br->rate_ref_kg_s, *beverloo_mass_rate(b, m));
  k.d_m = 1.0;  // d >= a
  EXPECT_EQ(kirya_rate_model(k, 0.01, m).error(), Status::out_of_domain);
}

TEST(DoseTime, Fix64AndFloatAgreeWithDouble) {
  const auto pd = profile<4>({{0, 9.81}, {20, 17.7}, {40, 1.57}});
  GravityProfile<Fix64, 4> px;
  GravityProfile<float, 4> pf;
  for (std::size_t i = 0; i < pd.size(); ++i) {
    ASSERT_EQ(
        px.push_back(Fix64::from_double(pd.view().t_s[i]), Fix64::from_double(pd.view().g_m_s2[i])),
        Status::ok);
    ASSERT_EQ(
        pf.push_back(static_cast<float>(pd.view().t_s[i]), static_cast<float>(pd.view().g_m_s2[i])),
        Status::ok);
  }
  const double want = *time_to_deliver(pd.view(), SqrtGravityRate<double>{0.002, 9.81}, 0.1, 1.0);
  const auto gx = time_to_deliver(
      px.view(), SqrtGravityRate<Fix64>{Fix64::from_double(0.002), Fix64::from_double(9.81)},
      Fix64::from_double(0.1), Fix64(1));
  const auto gf = time_to_deliver(pf.view(), SqrtGravityRate<float>{0.002f, 9.81f}, 0.1f, 1.0f);
  ASSERT_TRUE(gx);
  ASSERT_TRUE(gf);
  EXPECT_NEAR(gx->to_double() / want, 1.0, 1e-5);
  EXPECT_NEAR(static_cast<double>(*gf) / want, 1.0, 1e-6);
}
