// Evaluates every shared test vector (flight_vectors.hpp) with flightlib for scalar T and
// compares against the tolerance for T. Freestanding-safe: no heap, no exceptions, no I/O, no
// libm calls of its own, so a bare-metal image can call check_all_vectors<T>() and report the
// tally. A vector passes when all of its outputs (and expected statuses) match.
#pragma once

#include <type_traits>

#include "dosekit/flight/beverloo.hpp"
#include "dosekit/flight/dla.hpp"
#include "dosekit/flight/dose_time.hpp"
#include "dosekit/flight/fixed_point.hpp"
#include "dosekit/flight/gravity_profile.hpp"
#include "dosekit/flight/kirya.hpp"
#include "dosekit/flight/material.hpp"
#include "dosekit/flight/scalar.hpp"
#include "dosekit/flight/status.hpp"
#include "flight_vectors.hpp"

namespace dosekit::vectors {

struct VectorTally {
  unsigned passed;
  unsigned failed;
};

namespace detail {
constexpr double abs_d(double x) noexcept {
  return x < 0.0 ? -x : x;
}

template <class T>
constexpr double tolerance_for(const Tolerance& t) noexcept {
  if constexpr (std::is_same_v<T, float>) {
    return t.float_rel;
  } else if constexpr (std::is_same_v<T, double>) {
    return t.double_rel;
  } else {
    return t.fix64_rel;
  }
}

/// |got - want| <= tol |scale| (false for NaN).
constexpr bool near(double got, double want, double scale, double tol) noexcept {
  return abs_d(got - want) <= tol * abs_d(scale);
}

constexpr void count(VectorTally& t, bool ok) noexcept {
  if (ok) {
    ++t.passed;
  } else {
    ++t.failed;
  }
}

template <class T>
T in(double x) noexcept {
  return flight::from_double<T>(x);
}
template <class T>
double out(T x) noexcept {
  return flight::to_double(x);
}
}  // namespace detail

template <class T>
VectorTally check_kirya_vectors() noexcept {
  using namespace dosekit::flight;
  using detail::in;
  using detail::near;
  using detail::out;
  const double tol = detail::tolerance_for<T>(kKiryaTolerance);
  VectorTally tally{0, 0};
  for (const KiryaVector& v : kKiryaVectors) {
    KiryaParams<T> p;
    p.g_m_s2 = in<T>(v.g_m_s2);
    p.mu = in<T>(v.mu);
    p.a_m = in<T>(v.a_m);
    p.d_m = in<T>(v.d_m);
    p.kappa = in<T>(v.kappa);
    p.k2 = in<T>(v.k2);
    const Result<KiryaFlow<T>> f = kirya_flow(p);
    const Result<T> ve = kirya_exit_velocity(p, in<T>(v.x_m));
    bool ok = f.has_value() && ve.has_value();
    if (ok) {
      // zeta enters only as 1 + zeta, so its error is judged against 1 + zeta.
      ok = near(out(f->K1), v.K1, v.K1, tol) && near(out(f->chi), v.chi, v.chi, tol) &&
           near(out(f->zeta), v.zeta, 1.0 + v.zeta, tol) &&
           near(out(f->h_c_m), v.h_c_m, v.h_c_m, tol) &&
           near(out(f->Q_m2_s), v.Q_m2_s, v.Q_m2_s, tol) &&
           near(out(*ve), v.v_e_m_s, v.v_e_m_s, tol);
    }
    detail::count(tally, ok);
  }
  return tally;
}

template <class T>
VectorTally check_beverloo_vectors() noexcept {
  using namespace dosekit::flight;
  using detail::in;
  const double tol = detail::tolerance_for<T>(kBeverlooTolerance);
  VectorTally tally{0, 0};
  for (const BeverlooVector& v : kBeverlooVectors) {
    BeverlooParams<T> p;
    p.g_m_s2 = in<T>(v.g_m_s2);
    p.D_m = in<T>(v.D_m);
    p.d_m = in<T>(v.d_m);
    p.C = in<T>(v.C);
    p.k = in<T>(v.k);
    p.shape = v.shape == 0 ? OrificeShape::circle
                           : (v.shape == 1 ? OrificeShape::square : OrificeShape::slot);
    p.length_m = in<T>(v.length_m);
    Material<T> m;
    m.density_kg_m3 = in<T>(v.density_kg_m3);
    m.porosity = in<T>(v.porosity);
    const Result<T> w = beverloo_mass_rate(p, m);
    detail::count(tally, w.has_value() && detail::near(detail::out(*w), v.mass_rate_kg_s,
                                                       v.mass_rate_kg_s, tol));
  }
  return tally;
}

template <class T>
VectorTally check_dla_vectors() noexcept {
  using namespace dosekit::flight;
  using detail::in;
  using detail::near;
  using detail::out;
  const double tol = detail::tolerance_for<T>(kDlaTolerance);
  VectorTally tally{0, 0};
  for (const DlaVector& v : kDlaVectors) {
    DlaParams<T> p;
    p.xi_m = in<T>(v.xi_m);
    p.Q_m2_s = in<T>(v.Q_m2_s);
    p.a_m = in<T>(v.a_m);
    p.alpha_rad = in<T>(v.alpha_rad);
    p.h_m = in<T>(v.h_m);
    const Result<DlaConfig<T>> c = dla_configure(p);
    bool ok = c.has_value();
    if (ok) {
      const Result<DlaState<T>> s = dla_state(*c, in<T>(v.t_s));
      if (v.status == 0) {
        ok = s.has_value() && near(out(s->y_m), v.y_m, v.xi_m, tol) &&
             near(out(s->v_m_s), v.v_m_s, v.v_m_s, tol) && near(out(s->h1_m), v.h1_m, v.h1_m, tol);
      } else {
        ok = !s.has_value() && static_cast<int>(s.error()) == v.status;
      }
      const Result<T> te = dla_empty_time(*c);
      if (v.empty_status == 0) {
        ok = ok && te.has_value() && near(out(*te), v.T_empty_s, v.T_empty_s, tol);
      } else {
        ok = ok && !te.has_value() && static_cast<int>(te.error()) == v.empty_status;
      }
    }
    detail::count(tally, ok);
  }
  return tally;
}

template <class T>
VectorTally check_dose_vectors() noexcept {
  using namespace dosekit::flight;
  using detail::in;
  const double tol = detail::tolerance_for<T>(kDoseTolerance);
  VectorTally tally{0, 0};
  for (const DoseVector& v : kDoseVectors) {
    GravityProfile<T, 4> profile;
    bool ok = true;
    for (int i = 0; i < v.n && i < 4; ++i) {
      ok = ok && profile.push_back(in<T>(v.t_s[i]), in<T>(v.g_m_s2[i])) == Status::ok;
    }
    const SqrtGravityRate<T> rate{in<T>(v.rate_ref_kg_s), in<T>(v.g_ref_m_s2)};
    const Result<T> t = time_to_deliver(profile.view(), rate, in<T>(v.mass_kg), in<T>(v.t_start_s));
    if (v.status == 0) {
      // Error relative to the dose duration t_done - t_start (absolute times may be near 0).
      const double span = v.t_done_s - v.t_start_s;
      ok = ok && t.has_value() && detail::near(detail::out(*t), v.t_done_s, span, tol);
    } else {
      ok = ok && !t.has_value() && static_cast<int>(t.error()) == v.status;
    }
    detail::count(tally, ok);
  }
  return tally;
}

/// Every vector of every model for scalar T.
template <class T>
VectorTally check_all_vectors() noexcept {
  const VectorTally parts[] = {check_kirya_vectors<T>(), check_beverloo_vectors<T>(),
                               check_dla_vectors<T>(), check_dose_vectors<T>()};
  VectorTally total{0, 0};
  for (const VectorTally& p : parts) {
    total.passed += p.passed;
    total.failed += p.failed;
  }
  return total;
}

}  // namespace dosekit::vectors
