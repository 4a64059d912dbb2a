// Kirya's model (eqs 8-22): hand-solvable values, eq 17 integrated by GSL against eq 18 (incl.
// the removable singularity K1 = chi'), the physics trends, the orifice rates, bad input.
#include <gsl/gsl_errno.h>
#include <gsl/gsl_integration.h>
#include <gsl/gsl_roots.h>
#include <gtest/gtest.h>

#include <cmath>

#include "dosekit/flight/fixed_point.hpp"
#include "dosekit/flight/kirya.hpp"
#include "vectors/reference.hpp"

using namespace dosekit::flight;

namespace {
KiryaParams<double> params(double g, double mu, double a, double d) {
  KiryaParams<double> p;
  p.g_m_s2 = g;
  p.mu = mu;
  p.a_m = a;
  p.d_m = d;
  return p;
}

double q_of(const KiryaParams<double>& p) {
  return kirya_flow(p)->Q_m2_s;
}

/// Eq 17: integral of v_e over [-a/2, a/2] by GSL QAG (21-point Gauss-Kronrod) from flightlib's
/// own exit-velocity profile.
double integrate_eq17(const KiryaParams<double>& p) {
  gsl_integration_workspace* w = gsl_integration_workspace_alloc(200);
  gsl_function f;
  f.function = [](double x, void* ctx) {
    return *kirya_exit_velocity(*static_cast<const KiryaParams<double>*>(ctx), x);
  };
  f.params = const_cast<KiryaParams<double>*>(&p);
  double result = 0, err = 0;
  // |x| has a kink at 0: integrate the two halves separately.
  double left = 0, right = 0;
  gsl_integration_qag(&f, -p.a_m / 2, 0.0, 0.0, 1e-13, 200, GSL_INTEG_GAUSS21, w, &left, &err);
  gsl_integration_qag(&f, 0.0, p.a_m / 2, 0.0, 1e-13, 200, GSL_INTEG_GAUSS21, w, &right, &err);
  result = left + right;
  gsl_integration_workspace_free(w);
  return result;
}

/// mu* where K1 = chi' (the 0/0 of eq 18 as printed), by GSL Brent.
double singular_mu() {
  gsl_function f;
  f.function = [](double mu, void*) {
    return (mu + std::sqrt(1 + mu * mu)) / 2 - (mu + 1 / mu - std::sqrt(1 + mu * mu));
  };
  f.params = nullptr;
  gsl_root_fsolver* s = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
  gsl_root_fsolver_set(s, &f, 0.5, 0.9);
  double root = 0;
  for (int i = 0; i < 100; ++i) {
    gsl_root_fsolver_iterate(s);
    root = gsl_root_fsolver_root(s);
    if (gsl_root_test_interval(gsl_root_fsolver_x_lower(s), gsl_root_fsolver_x_upper(s), 0,
                               1e-15) == GSL_SUCCESS) {
      break;
    }
  }
  gsl_root_fsolver_free(s);
  return root;
}
}  // namespace

TEST(Kirya, CoefficientsMatchHandValuesAtMuOne) {
  // mu = 1: K1 = (1 + sqrt 2)/2, chi' = 2 - sqrt 2, h_c = K1 a/2, zeta = K1 (kappa d/a)^2 / 2.
  const auto f = kirya_flow(params(9.81, 1.0, 0.01, 0.001));
  ASSERT_TRUE(f);
  EXPECT_NEAR(f->K1, (1 + std::sqrt(2.0)) / 2, 1e-15);
  EXPECT_NEAR(f->chi, 2 - std::sqrt(2.0), 1e-15);
  EXPECT_NEAR(f->h_c_m, f->K1 * 0.005, 1e-17);
  EXPECT_NEAR(f->zeta, f->K1 * 1.0 * 1.0 / 2, 1e-15);  // kappa d / a = 1
  // Q from eq 18 as printed, evaluated by hand here.
  const double K1 = f->K1, chi = f->chi;
  const double q = 2.0 / 3.0 * std::pow(0.01, 1.5) * std::sqrt(9.81) / std::sqrt(1 + f->zeta) *
                   std::pow(K1, 1.5) / (K1 - chi) * (1 - std::pow(chi / K1, 1.5));
  EXPECT_NEAR(f->Q_m2_s / q, 1.0, 1e-14);
}

TEST(Kirya, Eq17IntegratedByGslEqualsEq18To1e10) {
  const double mu_star = singular_mu();
  EXPECT_NEAR(mu_star, 0.6780, 1e-3);
  std::vector<double> mus = {0.6780 - 1e-6, 0.6780, 0.6780 + 1e-6, mu_star};
  for (int i = 1; i <= 24; ++i) mus.push_back(i / 20.0);  // 0.05 .. 1.2 (the domain), exact ends
  for (const double mu : mus) {
    for (const double a : {0.002, 0.01, 0.1}) {
      const auto p = params(3.71, mu, a, std::min(a / 20, 0.003));  // d within the domain
      const double q = q_of(p);
      EXPECT_NEAR(integrate_eq17(p) / q, 1.0, 1e-10) << "mu " << mu << " a " << a;
    }
  }
}

TEST(Kirya, StableFormHasNoZeroOverZeroAtTheSingularFriction) {
  const double mu_star = singular_mu();
  for (const double dmu : {0.0, 1e-12, -1e-12, 1e-9}) {
    const double mu = mu_star + dmu;
    const auto f = kirya_flow(params(9.81, mu, 0.01, 1e-4));
    ASSERT_TRUE(f);
    ASSERT_TRUE(std::isfinite(f->Q_m2_s));
    // Long double literal eq 18 is still accurate 1e-9 away; at mu* itself the limit
    // (3/2) sqrt(K1) replaces the bracket.
    const long double K1 = dosekit::ref::kirya_K1(mu);
    const long double zeta = dosekit::ref::kirya_zeta(mu, 0.01L, 1e-4L, 10, 1);
    const long double limit =
        2.0L / 3.0L * powl(0.01L, 1.5L) * sqrtl(9.81L) / sqrtl(1 + zeta) * 1.5L * sqrtl(K1);
    EXPECT_NEAR(f->Q_m2_s / static_cast<double>(limit), 1.0, 1e-8) << dmu;
  }
}

TEST(Kirya, FlowScalesExactlyWithSqrtGravity) {
  for (const double mu : {0.1, 0.6, 1.2}) {
    const double q1 = q_of(params(2.0, mu, 0.01, 1e-4));
    EXPECT_NEAR(q_of(params(8.0, mu, 0.01, 1e-4)) / q1, 2.0, 1e-15);
    EXPECT_NEAR(q_of(params(0.5, mu, 0.01, 1e-4)) / q1, 0.5, 1e-15);
    EXPECT_NEAR(*kirya_ratio_same_mu(8.0, 2.0), 2.0, 1e-15);
  }
}

TEST(Kirya, FlowDecreasesWithFrictionUpToItsMinimumNearMuOne) {
  // Eq 18 falls with mu over Fig. 7's range (0.1-0.5) and on to mu ~ 0.97 (for zeta -> 0);
  // past that minimum it rises slightly again (by 1.1 % at mu = 1.2): a property of eq 18 as
  // printed, documented in docs/models.md.
  double prev = INFINITY;
  for (double mu = 0.05; mu <= 0.95; mu += 0.01) {
    const double q = q_of(params(9.81, mu, 0.01, 1e-5));
    EXPECT_LT(q, prev) << mu;
    prev = q;
  }
  const double q_min = q_of(params(9.81, 0.9696, 0.01, 1e-5));
  EXPECT_LT(q_min, q_of(params(9.81, 0.95, 0.01, 1e-5)));
  EXPECT_LT(q_min, q_of(params(9.81, 0.99, 0.01, 1e-5)));
  EXPECT_NEAR(q_of(params(9.81, 1.2, 0.01, 1e-5)) / q_min, 1.0111, 2e-4);
}

TEST(Kirya, LossCoefficientGrowsWithGrainToSlitRatio) {
  double prev_zeta = -1, prev_q = INFINITY;
  for (double d = 1e-5; d <= 0.003; d *= 1.5) {  // up to the domain's largest grain (a >= 3 d)
    const auto f = kirya_flow(params(9.81, 0.6, 0.01, d));
    ASSERT_TRUE(f);
    EXPECT_GT(f->zeta, prev_zeta);
    EXPECT_LT(f->Q_m2_s, prev_q);
    prev_zeta = f->zeta;
    prev_q = f->Q_m2_s;
  }
}

TEST(Kirya, ExitVelocityProfileIsSymmetricWithKnownCentreAndEdges) {
  const auto p = params(9.81, 0.4, 0.01, 1e-4);
  const auto f = *kirya_flow(p);
  const double s = std::sqrt(1 + f.zeta);
  EXPECT_NEAR(*kirya_exit_velocity(p, 0.0), std::sqrt(9.81 * f.K1 * 0.01) / s, 1e-15);
  EXPECT_NEAR(*kirya_exit_velocity(p, 0.005), std::sqrt(9.81 * f.chi * 0.01) / s, 1e-15);
  EXPECT_EQ(*kirya_exit_velocity(p, 0.003), *kirya_exit_velocity(p, -0.003));
  EXPECT_EQ(kirya_exit_velocity(p, 0.0051).error(), Status::out_of_domain);
  EXPECT_EQ(kirya_exit_velocity(p, std::nan("")).error(), Status::invalid_parameter);
}

TEST(Kirya, OrificeRatesAreQTimesLengthAndBulkDensity) {
  const auto p = params(3.71, 0.6, 0.01, 0.001);
  const Material<double> m{2900.0, 0.36};
  const auto r = kirya_orifice_rate(p, 0.01, m);
  ASSERT_TRUE(r);
  const double q = q_of(p);
  EXPECT_DOUBLE_EQ(r->volume_rate_m3_s, q * 0.01);
  EXPECT_NEAR(r->mass_rate_kg_s / (2900 * 0.64 * q * 0.01), 1.0, 1e-15);
  EXPECT_EQ(kirya_orifice_rate(p, 0.0, m).error(), Status::invalid_parameter);
  EXPECT_EQ(kirya_orifice_rate(p, 0.01, Material<double>{2900.0, 1.0}).error(),
            Status::invalid_parameter);
}

TEST(Kirya, Fig7NormalisationByOneReferenceFrictionFansOut) {
  // Same mu: exactly sqrt(g/g0). One reference mu0 = 0.1: curves for other mu sit below it.
  const double g0 = 9.81;
  for (const double g : {0.2 * g0, g0, 2 * g0}) {
    EXPECT_NEAR(*kirya_ratio_ref_mu(params(g, 0.1, 0.01, 1e-4), g0, 0.1), std::sqrt(g / g0), 1e-15);
    const double r3 = *kirya_ratio_ref_mu(params(g, 0.3, 0.01, 1e-4), g0, 0.1);
    const double r5 = *kirya_ratio_ref_mu(params(g, 0.5, 0.01, 1e-4), g0, 0.1);
    EXPECT_LT(r3, std::sqrt(g / g0));
    EXPECT_LT(r5, r3);
  }
  EXPECT_EQ(kirya_ratio_ref_mu(params(9.81, 0.3, 0.01, 1e-4), 9.81, -1.0).error(),
            Status::invalid_parameter);
}

template <class T>
class KiryaBadInput : public ::testing::Test {};
using ScalarTypes = ::testing::Types<float, double, Fix64>;
TYPED_TEST_SUITE(KiryaBadInput, ScalarTypes);

TYPED_TEST(KiryaBadInput, GivesNamedErrorsNeverNaN) {
  using T = TypeParam;
  auto base = [] {
    KiryaParams<T> p;
    p.g_m_s2 = from_double<T>(3.71);
    p.mu = from_double<T>(0.6);
    p.a_m = from_double<T>(0.01);
    p.d_m = from_double<T>(0.001);
    return p;
  };
  ASSERT_TRUE(kirya_flow(base()));
  const double bad[] = {0.0, -1.0, NAN, INFINITY};
  for (const double b : bad) {
    for (int field = 0; field < 6; ++field) {
      auto p = base();
      T* fields[] = {&p.g_m_s2, &p.mu, &p.a_m, &p.d_m, &p.kappa, &p.k2};
      *fields[field] = from_double<T>(b);
      const auto r = kirya_flow(p);
      ASSERT_FALSE(r) << "field " << field << " value " << b;
      EXPECT_EQ(r.error(), Status::invalid_parameter);
    }
  }
  auto p = base();
  p.d_m = p.a_m;
  EXPECT_EQ(kirya_flow(p).error(), Status::out_of_domain);
  p.d_m = from_double<T>(0.02);
  EXPECT_EQ(kirya_flow(p).error(), Status::out_of_domain);
}

TEST(Kirya, Fix64RefusesInputsThatWouldWrapBeforeEvaluating) {
  // sqrt(a g) a at g = 1e9, a = 1e6 m would overflow Q31.32; such inputs lie far outside the
  // accepted domain (domain.hpp) and are refused there, before any product is formed.
  KiryaParams<Fix64> p;
  p.g_m_s2 = Fix64::from_double(1e9);
  p.a_m = Fix64::from_double(1e6);
  p.d_m = Fix64::from_double(1.0);
  EXPECT_EQ(kirya_flow(p).error(), Status::out_of_domain);
}
