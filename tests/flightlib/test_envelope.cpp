// Worst relative error of every entry point and scalar type against the long double reference
// (tests/vectors/reference.hpp, the paper's equations written literally) over the operating
// envelope (docs/models.md): g 0.05-3 g0, mu 0.05-1.2, a 2-100 mm, d 10 um-3 mm (d < a; Beverloo
// D >= 2 k d). Prints the table published in docs/models.md and asserts the published bounds.
// DLA y is judged relative to the layer's start height xi (y -> 0 at the exit).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "dosekit/flight/beverloo.hpp"
#include "dosekit/flight/dla.hpp"
#include "dosekit/flight/domain.hpp"
#include "dosekit/flight/dose_time.hpp"
#include "dosekit/flight/fixed_point.hpp"
#include "dosekit/flight/kirya.hpp"
#include "dosekit/flight/units.hpp"
#include "vectors/reference.hpp"

using namespace dosekit::flight;
using ld = long double;

namespace {
using dosekit::flight::kG0;
constexpr double kPi = 3.14159265358979323846;

struct Worst {
  double dbl = 0, flt = 0, fix = 0;
  long count = 0;
  long failures = 0;  // a status where the reference has a value
};
std::map<std::string, Worst>& table() {
  static std::map<std::string, Worst> t;
  return t;
}

template <class T>
double& slot(Worst& w) {
  if constexpr (std::is_same_v<T, double>) return w.dbl;
  if constexpr (std::is_same_v<T, float>) return w.flt;
  if constexpr (std::is_same_v<T, Fix64>) return w.fix;
}

template <class T>
void record(const std::string& name, double got, ld want, ld scale) {
  Worst& w = table()[name];
  const double e = static_cast<double>(fabsl(static_cast<ld>(got) - want) / fabsl(scale));
  double& s = slot<T>(w);
  s = std::isfinite(e) ? std::fmax(s, e) : INFINITY;
  if constexpr (std::is_same_v<T, double>) ++w.count;
}
template <class T>
void record_failure(const std::string& name) {
  ++table()[name].failures;
  slot<T>(table()[name]) = INFINITY;
}

template <class T>
T in(double x) {
  return from_double<T>(x);
}

std::vector<double> grid(double lo, double hi, int n, bool log) {
  std::vector<double> v;
  for (int i = 0; i < n; ++i) {
    const double f = n == 1 ? 0.0 : static_cast<double>(i) / (n - 1);
    v.push_back(log ? lo * std::pow(hi / lo, f) : lo + (hi - lo) * f);
  }
  return v;
}

template <class T>
void kirya_sweep() {
  for (const double g : grid(0.05 * kG0, 3 * kG0, 6, true)) {
    for (const double mu : grid(0.05, 1.2, 14, false)) {
      for (const double a : grid(0.002, 0.1, 5, true)) {
        for (const double d : grid(1e-5, 0.003, 5, true)) {
          if (a < dosekit::flight::domain::kOpeningOverGrain * d) continue;
          KiryaParams<T> p;
          p.g_m_s2 = in<T>(g), p.mu = in<T>(mu), p.a_m = in<T>(a), p.d_m = in<T>(d);
          const auto f = kirya_flow(p);
          if (!f) {
            record_failure<T>("kirya_flow Q");
            continue;
          }
          record<T>("kirya_flow Q", to_double(f->Q_m2_s), dosekit::ref::kirya_Q(g, mu, a, d, 10, 1),
                    dosekit::ref::kirya_Q(g, mu, a, d, 10, 1));
          const ld K1 = dosekit::ref::kirya_K1(mu), chi = dosekit::ref::kirya_chi(mu);
          const ld zeta = dosekit::ref::kirya_zeta(mu, a, d, 10, 1),
                   hc = dosekit::ref::kirya_h_c(mu, a);
          record<T>("kirya_flow K1, chi', h_c", to_double(f->K1), K1, K1);
          record<T>("kirya_flow K1, chi', h_c", to_double(f->chi), chi, chi);
          record<T>("kirya_flow K1, chi', h_c", to_double(f->h_c_m), hc, hc);
          record<T>("kirya_flow zeta (rel. to 1+zeta)", to_double(f->zeta), zeta, 1 + zeta);
          for (const double fx : {0.0, 0.2, -0.35, 0.5, -0.5}) {
            const double x = fx * a;
            const auto v = kirya_exit_velocity(p, in<T>(x));
            const ld want = dosekit::ref::kirya_v_e(g, mu, a, d, 10, 1, x);
            if (!v) {
              record_failure<T>("kirya_exit_velocity");
            } else {
              record<T>("kirya_exit_velocity", to_double(*v), want, want);
            }
          }
          // Fig. 7 normalisations: by the same mu (sqrt(g/g0)) and by one reference mu0 = 0.3.
          const auto rs = kirya_ratio_same_mu(in<T>(g), in<T>(kG0));
          const ld want_rs = sqrtl(static_cast<ld>(g) / static_cast<ld>(kG0));
          if (!rs) {
            record_failure<T>("kirya_ratio_same_mu");
          } else {
            record<T>("kirya_ratio_same_mu", to_double(*rs), want_rs, want_rs);
          }
          const auto rr = kirya_ratio_ref_mu(p, in<T>(kG0), in<T>(0.3));
          const ld want_rr = dosekit::ref::kirya_Q(g, mu, a, d, 10, 1) /
                             dosekit::ref::kirya_Q(kG0, 0.3, a, d, 10, 1);
          if (!rr) {
            record_failure<T>("kirya_ratio_ref_mu (mu0 = 0.3)");
          } else {
            record<T>("kirya_ratio_ref_mu (mu0 = 0.3)", to_double(*rr), want_rr, want_rr);
          }
          const auto o = kirya_orifice_rate(p, in<T>(a), Material<T>{});
          const ld mass = 2900.0L * (1 - 0.36L) * dosekit::ref::kirya_Q(g, mu, a, d, 10, 1) * a;
          if (!o) {
            record_failure<T>("kirya_orifice_rate (L = a)");
          } else {
            record<T>("kirya_orifice_rate (L = a)", to_double(o->mass_rate_kg_s), mass, mass);
          }
        }
      }
    }
  }
}

template <class T>
void beverloo_sweep() {
  const char* names[] = {"beverloo_mass_rate circle", "beverloo_mass_rate square",
                         "beverloo_mass_rate slot (L 5-100 mm)"};
  for (const double g : grid(0.05 * kG0, 3 * kG0, 6, true)) {
    for (const double D : grid(0.002, 0.1, 8, true)) {
      for (const double d : grid(1e-5, 0.003, 6, true)) {
        if (D < 2 * 1.5 * d) continue;
        for (int shape = 0; shape < 3; ++shape) {
          for (const double L : shape == 2 ? grid(0.005, 0.1, 3, true) : std::vector<double>{0.0}) {
            BeverlooParams<T> p;
            p.g_m_s2 = in<T>(g), p.D_m = in<T>(D), p.d_m = in<T>(d), p.length_m = in<T>(L);
            p.shape = static_cast<OrificeShape>(shape);
            const auto w = beverloo_mass_rate(p, Material<T>{});
            const ld want = dosekit::ref::beverloo_W(g, D, d, 0.58, 1.5, shape, L, 2900, 0.36);
            if (!w) {
              record_failure<T>(names[shape]);
            } else {
              record<T>(names[shape], to_double(*w), want, want);
            }
          }
        }
      }
    }
  }
}

template <class T>
void dla_sweep() {
  for (const double xi : {0.02, 0.05, 0.1, 0.2, 0.3}) {
    for (const double Q : grid(1e-4, 1e-2, 5, true)) {
      for (const double a : grid(0.002, 0.1, 5, true)) {
        for (const double alpha : {kPi / 6, kPi / 4, kPi / 3, kPi / 2, 2 * kPi / 3}) {
          ld T_ref = 0;
          if (!dosekit::ref::dla_empty_time_by_bisection(xi, Q, a, alpha, 0.001, T_ref)) continue;
          const auto c = dla_configure(
              DlaParams<T>{in<T>(xi), in<T>(Q), in<T>(a), in<T>(alpha), in<T>(0.001)});
          if (!c) {
            record_failure<T>("dla_empty_time");
            continue;
          }
          const auto te = dla_empty_time(*c);
          if (!te) {
            record_failure<T>("dla_empty_time");
          } else {
            record<T>("dla_empty_time", to_double(*te), T_ref, T_ref);
          }
          for (const double f : {0.0, 0.1, 0.3, 0.5, 0.7, 0.9, 0.99, 0.999}) {
            const double t = f * static_cast<double>(T_ref);
            const auto r = dosekit::ref::dla_literal(xi, Q, a, alpha, 0.001, t);
            const auto s = dla_state(*c, in<T>(t));
            if (!s) {
              record_failure<T>("dla_state y (rel. to xi)");
              continue;
            }
            record<T>("dla_state y (rel. to xi)", to_double(s->y_m), r.y, xi);
            record<T>("dla_state v", to_double(s->v_m_s), r.v, r.v);
            record<T>("dla_state h1", to_double(s->h1_m), r.h1, r.h1);
          }
        }
      }
    }
  }
}

template <class T>
void dose_sweep() {
  struct Profile {
    int n;
    double t[6], g[6];
  };
  const Profile profiles[] = {
      {1, {0}, {3.71}},
      {2, {0, 100}, {0.05 * kG0, 3 * kG0}},
      {6, {0, 20, 40, 62, 80, 100}, {9.81, 17.7, 1.57, 1.57, 17.7, 9.81}},  // parabola
      {4, {0, 10, 30, 31}, {1.62, 1.62, 19.6, 19.6}},  // Fig. 11: Moon, then 2 g
      {3, {0, 10, 12}, {9.81, 0.0, 3.71}},             // a zero-g instant
  };
  for (const Profile& pr : profiles) {
    GravityProfile<T, 6> p;
    for (int i = 0; i < pr.n; ++i)
      ASSERT_EQ(p.push_back(in<T>(pr.t[i]), in<T>(pr.g[i])), Status::ok);
    for (const double rate : {1e-4, 1e-3, 1e-2}) {
      for (const double t0 : {-3.0, 0.0, 15.0, 50.0}) {
        for (const double flow_s : {0.5, 5.0, 30.0, 120.0}) {
          const double mass = rate * flow_s;
          ld want = 0;
          if (!dosekit::ref::dose_time_by_bisection(pr.t, pr.g, pr.n, rate, 9.81, mass, t0, want))
            continue;
          const auto got = time_to_deliver(p.view(), SqrtGravityRate<T>{in<T>(rate), in<T>(9.81)},
                                           in<T>(mass), in<T>(t0));
          if (!got) {
            record_failure<T>("time_to_deliver (rel. to t_done - t_start)");
          } else {
            record<T>("time_to_deliver (rel. to t_done - t_start)", to_double(*got), want,
                      want - t0);
          }
        }
      }
    }
  }
}

template <class T>
void sweep_all() {
  kirya_sweep<T>();
  beverloo_sweep<T>();
  dla_sweep<T>();
  dose_sweep<T>();
}

/// The published bounds (docs/models.md): {double, float, Fix64}.
struct Bound {
  double dbl, flt, fix;
};
const std::map<std::string, Bound>& bounds() {
  static const std::map<std::string, Bound> b = {
      {"kirya_flow Q", {1e-12, 1e-5, 1e-3}},
      {"kirya_flow K1, chi', h_c", {1e-12, 1e-5, 1e-3}},
      {"kirya_flow zeta (rel. to 1+zeta)", {1e-12, 1e-5, 1e-3}},
      {"kirya_exit_velocity", {1e-12, 1e-5, 1e-3}},
      {"kirya_orifice_rate (L = a)", {1e-12, 1e-5, 1e-3}},
      {"kirya_ratio_same_mu", {1e-12, 1e-5, 1e-3}},
      {"kirya_ratio_ref_mu (mu0 = 0.3)", {1e-12, 1e-5, 1e-3}},
      {"beverloo_mass_rate circle", {1e-12, 1e-5, 1e-3}},
      {"beverloo_mass_rate square", {1e-12, 1e-5, 1e-3}},
      {"beverloo_mass_rate slot (L 5-100 mm)", {1e-12, 1e-5, 1e-3}},
      {"dla_empty_time", {1e-12, 1e-5, 1e-3}},
      {"dla_state y (rel. to xi)", {1e-12, 1e-5, 1e-3}},
      // float misses the 1e-5 aim here: near the exit eq 6 amplifies rounding by
      // tau / (2 h12^2) (up to ~1e3 in the envelope); measured 5.3e-5 (v), 3.1e-5 (h1).
      {"dla_state v", {1e-12, 1e-4, 1e-3}},
      {"dla_state h1", {1e-12, 1e-4, 1e-3}},
      {"time_to_deliver (rel. to t_done - t_start)", {1e-12, 1e-5, 1e-3}},
  };
  return b;
}
}  // namespace

TEST(Envelope, WorstRelativeErrorOfEveryEntryPointIsWithinItsPublishedBound) {
  table().clear();
  sweep_all<double>();
  sweep_all<float>();
  sweep_all<Fix64>();
  std::printf("| entry point | points | double | float | Fix64 |\n|---|---|---|---|---|\n");
  for (const auto& [name, w] : table()) {
    std::printf("| %s | %ld | %.2g | %.2g | %.2g |\n", name.c_str(), w.count, w.dbl, w.flt, w.fix);
  }
  ASSERT_EQ(table().size(), bounds().size());
  for (const auto& [name, w] : table()) {
    ASSERT_TRUE(bounds().count(name)) << name;
    const Bound& b = bounds().at(name);
    EXPECT_EQ(w.failures, 0) << name;
    EXPECT_GT(w.count, 50) << name;
    EXPECT_LE(w.dbl, b.dbl) << name << " double";
    EXPECT_LE(w.flt, b.flt) << name << " float";
    EXPECT_LE(w.fix, b.fix) << name << " Fix64";
  }
}

// ---- The accepted domain (domain.hpp), densely --------------------------------------------
// Kirya and Beverloo at random points spread over the whole domain box (log-uniform for the
// scale parameters, uniform for mu, C, k), plus every corner of the box, for all three types;
// the worst relative errors must sit within the same published bounds. And each parameter
// just outside its range is refused with out_of_domain, at its edge accepted.
namespace {

struct Draw {
  std::uint64_t s = 0x9E3779B97F4A7C15ULL;
  double unit() {  // xorshift64*: fixed, the same points on every host
    s ^= s >> 12, s ^= s << 25, s ^= s >> 27;
    return static_cast<double>((s * 2685821657736338717ULL) >> 11) * 0x1.0p-53;
  }
  double lin(double lo, double hi) { return lo + (hi - lo) * unit(); }
  double log(double lo, double hi) { return lo * std::pow(hi / lo, unit()); }
};

struct KiryaPoint {
  double g, mu, a, d, kappa, k2, L, rho_b, fx;
};
struct BeverlooPoint {
  double g, D, d, C, k, L, rho_b;
  int shape;
};

// One evaluation into `t`: its relative error against `want` (scaled by `scale`), or a failure
// when the entry point refused an input inside the domain.
template <class T>
void note(std::map<std::string, Worst>& t, const std::string& name, bool ok, double got, ld want,
          ld scale) {
  Worst& w = t[name];
  double& s = slot<T>(w);
  if constexpr (std::is_same_v<T, double>) ++w.count;
  if (!ok) {
    ++w.failures;
    s = INFINITY;
    return;
  }
  const double e = static_cast<double>(fabsl(static_cast<ld>(got) - want) / fabsl(scale));
  s = std::isfinite(e) ? std::fmax(s, e) : INFINITY;
}

template <class T>
void kirya_point(const KiryaPoint& q, std::map<std::string, Worst>& t) {
  KiryaParams<T> p;
  p.g_m_s2 = in<T>(q.g), p.mu = in<T>(q.mu), p.a_m = in<T>(q.a), p.d_m = in<T>(q.d);
  p.kappa = in<T>(q.kappa), p.k2 = in<T>(q.k2);
  const ld Q = dosekit::ref::kirya_Q(q.g, q.mu, q.a, q.d, q.kappa, q.k2);
  const auto f = kirya_flow(p);
  note<T>(t, "kirya_flow Q", f.has_value(), f ? to_double(f->Q_m2_s) : 0.0, Q, Q);
  const double x = q.fx * q.a;
  const auto v = kirya_exit_velocity(p, in<T>(x));
  const ld ve = dosekit::ref::kirya_v_e(q.g, q.mu, q.a, q.d, q.kappa, q.k2, x);
  note<T>(t, "kirya_exit_velocity", v.has_value(), v ? to_double(*v) : 0.0, ve, ve);
  const auto o = kirya_orifice_rate(p, in<T>(q.L), Material<T>{in<T>(q.rho_b), in<T>(0.0)});
  const ld m = static_cast<ld>(q.rho_b) * Q * q.L;
  note<T>(t, "kirya_orifice_rate", o.has_value(), o ? to_double(o->mass_rate_kg_s) : 0.0, m, m);
}

template <class T>
void beverloo_point(const BeverlooPoint& q, std::map<std::string, Worst>& t) {
  static const char* names[] = {"beverloo_mass_rate circle", "beverloo_mass_rate square",
                                "beverloo_mass_rate slot"};
  BeverlooParams<T> p;
  p.g_m_s2 = in<T>(q.g), p.D_m = in<T>(q.D), p.d_m = in<T>(q.d), p.C = in<T>(q.C);
  p.k = in<T>(q.k), p.length_m = in<T>(q.L), p.shape = static_cast<OrificeShape>(q.shape);
  const auto w = beverloo_mass_rate(p, Material<T>{in<T>(q.rho_b), in<T>(0.0)});
  const ld want = dosekit::ref::beverloo_W(q.g, q.D, q.d, q.C, q.k, q.shape, q.L, q.rho_b, 0.0);
  note<T>(t, names[q.shape], w.has_value(), w ? to_double(*w) : 0.0, want, want);
}

namespace dm = dosekit::flight::domain;

// A point from `at(bit, lo, hi, log)`: a random draw (bit ignored) or a corner of the box (the
// bit of the corner's number picks lo or hi). The grain is drawn last, up to the largest the
// opening allows, a hair inside that edge (it rounds either way once converted to Fix64).
template <class At>
KiryaPoint kirya_at(At at, double fx) {
  KiryaPoint q{at(0, dm::kGMin, dm::kGMax, true),
               at(1, dm::kMuMin, dm::kMuMax, false),
               at(2, dm::kOpeningMin, dm::kOpeningMax, true),
               0.0,
               at(4, dm::kKappaMin, dm::kKappaMax, false),
               at(5, dm::kK2Min, dm::kK2Max, false),
               at(6, dm::kLengthMin, dm::kLengthMax, true),
               at(7, dm::kBulkMin, dm::kBulkMax, true),
               fx};
  q.d = at(3, dm::kGrainMin, std::min(dm::kGrainMax, q.a / dm::kOpeningOverGrain * 0.999999), true);
  return q;
}

template <class At>
BeverlooPoint beverloo_at(At at, int shape) {
  BeverlooPoint q{at(0, dm::kGMin, dm::kGMax, true),
                  at(1, dm::kOpeningMin, dm::kOpeningMax, true),
                  0.0,
                  at(3, dm::kCMin, dm::kCMax, false),
                  at(4, 0.0, dm::kKMax, false),
                  at(5, dm::kLengthMin, dm::kLengthMax, true),
                  at(6, dm::kBulkMin, dm::kBulkMax, true),
                  shape};
  const double d_max = q.k > 0 ? q.D / (dm::kOpeningOverKd * q.k) : dm::kGrainMax;
  q.d = at(2, dm::kGrainMin, std::min(dm::kGrainMax, d_max * 0.999999), true);
  return q;
}

struct DlaPoint {
  double xi, Q, a, alpha, h;
};

template <class At>
DlaPoint dla_at(At at) {
  return {at(0, dm::kXiMin, dm::kXiMax, true), at(1, dm::kDlaQMin, dm::kDlaQMax, true),
          at(2, dm::kOpeningMin, dm::kOpeningMax, true), at(3, dm::kAlphaMin, dm::kAlphaMax, false),
          at(4, dm::kLayerMin, dm::kLayerMax, true)};
}

// T_empty, and y (relative to xi), v and h1 at `fracs` of T_empty; configurations whose layer
// cannot reach the slit (A <= B in the reference) are skipped, as in the grid sweep.
template <class T>
void dla_point(const DlaPoint& q, std::initializer_list<double> fracs,
               std::map<std::string, Worst>& t) {
  ld T_ref = 0;
  if (!dosekit::ref::dla_empty_time_by_bisection(q.xi, q.Q, q.a, q.alpha, q.h, T_ref)) return;
  const auto c =
      dla_configure(DlaParams<T>{in<T>(q.xi), in<T>(q.Q), in<T>(q.a), in<T>(q.alpha), in<T>(q.h)});
  const auto te = c ? dla_empty_time(*c) : Result<T>(fail(c.error()));
  note<T>(t, "dla_empty_time", te.has_value(), te ? to_double(*te) : 0.0, T_ref, T_ref);
  for (const double f : fracs) {
    const double ts = f * static_cast<double>(T_ref);
    const auto r = dosekit::ref::dla_literal(q.xi, q.Q, q.a, q.alpha, q.h, ts);
    const auto st = c ? dla_state(*c, in<T>(ts)) : Result<DlaState<T>>(fail(c.error()));
    note<T>(t, "dla_state y (rel. to xi)", st.has_value(), st ? to_double(st->y_m) : 0.0, r.y,
            q.xi);
    note<T>(t, "dla_state v", st.has_value(), st ? to_double(st->v_m_s) : 0.0, r.v, r.v);
    note<T>(t, "dla_state h1", st.has_value(), st ? to_double(st->h1_m) : 0.0, r.h1, r.h1);
  }
}

// time_to_deliver on a random profile of 1-6 points (a tenth of its g values 0, the others
// log-uniform in [kGMin, kGMax]; times from -1e3 s over a span of 1-1e4 s), rate and g_ref
// log-uniform over their ranges, a mass of 0.1-1e4 s of flow at g_ref (inside its range), a
// start anywhere from 100 s before the profile to 100 s after it. Cases whose mass is never
// reached (g 0 at the end) are skipped, as in the grid sweep. The error is relative to
// t_done - t_start + |t_start|: a time on a clock far from 0 carries its own rounding (float's
// ulp at 1e4 s is 1e-3 s), which no dosing-time solver removes.
struct DosePoint {
  int n;
  double t[6], g[6];
  double rate, g_ref, mass, t0;
};

DosePoint dose_draw(Draw& r) {
  DosePoint q{};
  q.n = 1 + static_cast<int>(r.unit() * 6.0) % 6;
  const double t_first = r.lin(-1e3, 1e3), span = r.log(1.0, 1e4);
  for (int i = 0; i < q.n; ++i) {
    q.t[i] = q.n == 1 ? t_first : t_first + span * i / (q.n - 1);
    q.g[i] = r.unit() < 0.1 ? 0.0 : r.log(dm::kGMin, dm::kGMax);
  }
  q.rate = r.log(dm::kDoseRateMin, dm::kDoseRateMax);
  q.g_ref = r.log(dm::kGMin, dm::kGMax);
  q.mass = std::clamp(q.rate * r.log(0.1, 1e4), dm::kDoseMassMin, dm::kDoseMassMax);
  q.t0 = r.lin(t_first - 100.0, t_first + span + 100.0);
  return q;
}

template <class T>
void dose_point(const DosePoint& q, std::map<std::string, Worst>& t) {
  ld want = 0;
  if (!dosekit::ref::dose_time_by_bisection(q.t, q.g, q.n, q.rate, q.g_ref, q.mass, q.t0, want))
    return;
  GravityProfile<T, 6> p;
  for (int i = 0; i < q.n; ++i) ASSERT_EQ(p.push_back(in<T>(q.t[i]), in<T>(q.g[i])), Status::ok);
  const auto got = time_to_deliver(p.view(), SqrtGravityRate<T>{in<T>(q.rate), in<T>(q.g_ref)},
                                   in<T>(q.mass), in<T>(q.t0));
  note<T>(t, "time_to_deliver (rel. to t_done - t_start + |t_start|)", got.has_value(),
          got ? to_double(*got) : 0.0, want, want - q.t0 + fabsl(q.t0));
}

std::vector<KiryaPoint> kirya_points(int n) {
  std::vector<KiryaPoint> v;
  Draw r;
  const auto draw = [&](int, double lo, double hi, bool log) {
    return log ? r.log(lo, hi) : r.lin(lo, hi);
  };
  for (int i = 0; i < n; ++i) v.push_back(kirya_at(draw, r.lin(-0.499, 0.499)));
  for (int c = 0; c < 256; ++c) {
    v.push_back(kirya_at(
        [c](int bit, double lo, double hi, bool) { return (c >> bit) & 1 ? hi : lo; }, 0.499));
  }
  return v;
}

std::vector<BeverlooPoint> beverloo_points(int n) {
  std::vector<BeverlooPoint> v;
  Draw r;
  const auto draw = [&](int, double lo, double hi, bool log) {
    return log ? r.log(lo, hi) : r.lin(lo, hi);
  };
  for (int i = 0; i < n; ++i) v.push_back(beverloo_at(draw, i % 3));
  for (int c = 0; c < 3 * 128; ++c) {
    v.push_back(beverloo_at(
        [c](int bit, double lo, double hi, bool) { return (c >> bit) & 1 ? hi : lo; }, c / 128));
  }
  return v;
}

}  // namespace

TEST(Envelope, DenseSweepOfTheAcceptedDomainStaysWithinThePublishedBounds) {
  std::map<std::string, Worst> t;
  for (const KiryaPoint& q : kirya_points(200000)) {
    kirya_point<double>(q, t);
    kirya_point<float>(q, t);
    kirya_point<Fix64>(q, t);
  }
  for (const BeverlooPoint& q : beverloo_points(300000)) {
    beverloo_point<double>(q, t);
    beverloo_point<float>(q, t);
    beverloo_point<Fix64>(q, t);
  }
  {
    Draw r;
    const auto draw = [&](int, double lo, double hi, bool log) {
      return log ? r.log(lo, hi) : r.lin(lo, hi);
    };
    for (int i = 0; i < 20000; ++i) {
      const DlaPoint q = dla_at(draw);
      const double f1 = r.lin(0.0, 0.999), f2 = r.lin(0.9, 0.999);
      dla_point<double>(q, {f1, f2}, t);
      dla_point<float>(q, {f1, f2}, t);
      dla_point<Fix64>(q, {f1, f2}, t);
    }
    for (int c = 0; c < 32; ++c) {
      const DlaPoint q =
          dla_at([c](int bit, double lo, double hi, bool) { return (c >> bit) & 1 ? hi : lo; });
      for (const auto fn : {&dla_point<double>, &dla_point<float>, &dla_point<Fix64>}) {
        fn(q, {0.0, 0.5, 0.9, 0.99, 0.999}, t);
      }
    }
  }
  {
    Draw r;
    for (int i = 0; i < 20000; ++i) {
      const DosePoint q = dose_draw(r);
      dose_point<double>(q, t);
      dose_point<float>(q, t);
      dose_point<Fix64>(q, t);
    }
  }
  std::printf("| entry point (dense) | points | double | float | Fix64 |\n|---|---|---|---|---|\n");
  for (const auto& [name, w] : t) {
    std::printf("| %s | %ld | %.2g | %.2g | %.2g |\n", name.c_str(), w.count, w.dbl, w.flt, w.fix);
    EXPECT_EQ(w.failures, 0) << name;
    EXPECT_GT(w.count, 1000) << name;
    const Bound& b = name.rfind("dla_", 0) == 0 ? bounds().at(name) : Bound{1e-12, 1e-5, 1e-3};
    EXPECT_LE(w.dbl, b.dbl) << name;
    EXPECT_LE(w.flt, b.flt) << name;
    EXPECT_LE(w.fix, b.fix) << name;
  }
  EXPECT_EQ(t.size(), 11u);
}

TEST(Envelope, EachParameterJustOutsideTheDomainIsRefused) {
  const double up = 1 + 1e-9, down = 1 - 1e-9;
  auto kirya = [](auto edit) {
    KiryaParams<double> p;  // defaults: inside
    edit(p);
    return kirya_flow(p) ? Status::ok : kirya_flow(p).error();
  };
  EXPECT_EQ(kirya([](auto&) {}), Status::ok);
  EXPECT_EQ(kirya([&](auto& p) { p.g_m_s2 = dm::kGMin * down; }), Status::out_of_domain);
  EXPECT_EQ(kirya([&](auto& p) { p.g_m_s2 = dm::kGMin; }), Status::ok);
  EXPECT_EQ(kirya([&](auto& p) { p.g_m_s2 = dm::kGMax * up; }), Status::out_of_domain);
  EXPECT_EQ(kirya([&](auto& p) { p.g_m_s2 = dm::kGMax; }), Status::ok);
  EXPECT_EQ(kirya([&](auto& p) { p.mu = dm::kMuMin * down; }), Status::out_of_domain);
  EXPECT_EQ(kirya([&](auto& p) { p.mu = dm::kMuMax * up; }), Status::out_of_domain);
  EXPECT_EQ(kirya([&](auto& p) { p.a_m = dm::kOpeningMax * up; }), Status::out_of_domain);
  EXPECT_EQ(kirya([&](auto& p) { p.a_m = dm::kOpeningMin * down, p.d_m = 1e-4; }),
            Status::out_of_domain);
  EXPECT_EQ(kirya([&](auto& p) { p.d_m = dm::kGrainMin * down; }), Status::out_of_domain);
  EXPECT_EQ(kirya([&](auto& p) { p.d_m = dm::kGrainMax * up, p.a_m = 0.05; }),
            Status::out_of_domain);
  EXPECT_EQ(kirya([&](auto& p) { p.a_m = 0.006, p.d_m = 0.002 * up; }), Status::out_of_domain);
  EXPECT_EQ(kirya([&](auto& p) { p.a_m = 0.006, p.d_m = 0.002 * down; }), Status::ok);
  EXPECT_EQ(kirya([&](auto& p) { p.kappa = dm::kKappaMax * up; }), Status::out_of_domain);
  EXPECT_EQ(kirya([&](auto& p) { p.kappa = dm::kKappaMin * down; }), Status::out_of_domain);
  EXPECT_EQ(kirya([&](auto& p) { p.k2 = dm::kK2Max * up; }), Status::out_of_domain);
  EXPECT_EQ(kirya([&](auto& p) { p.k2 = dm::kK2Min * down; }), Status::out_of_domain);
  const KiryaParams<double> kp;
  EXPECT_EQ(kirya_orifice_rate(kp, dm::kLengthMax * up, Material<double>{}).error(),
            Status::out_of_domain);
  EXPECT_EQ(kirya_orifice_rate(kp, 0.01, Material<double>{20000.0, 0.0}).error(),
            Status::out_of_domain);
  EXPECT_TRUE(kirya_orifice_rate(kp, dm::kLengthMin, Material<double>{}).has_value());

  auto bev = [](auto edit) {
    BeverlooParams<double> p;
    Material<double> m;
    edit(p, m);
    const auto w = beverloo_mass_rate(p, m);
    return w ? Status::ok : w.error();
  };
  EXPECT_EQ(bev([](auto&, auto&) {}), Status::ok);
  EXPECT_EQ(bev([&](auto& p, auto&) { p.g_m_s2 = dm::kGMin * down; }), Status::out_of_domain);
  EXPECT_EQ(bev([&](auto& p, auto&) { p.g_m_s2 = dm::kGMax * up; }), Status::out_of_domain);
  EXPECT_EQ(bev([&](auto& p, auto&) { p.D_m = dm::kOpeningMax * up; }), Status::out_of_domain);
  EXPECT_EQ(bev([&](auto& p, auto&) { p.D_m = dm::kOpeningMin * down, p.d_m = 1e-4; }),
            Status::out_of_domain);
  EXPECT_EQ(bev([&](auto& p, auto&) { p.d_m = dm::kGrainMin * down; }), Status::out_of_domain);
  EXPECT_EQ(bev([&](auto& p, auto&) { p.C = dm::kCMax * up; }), Status::out_of_domain);
  EXPECT_EQ(bev([&](auto& p, auto&) { p.C = dm::kCMin * down; }), Status::out_of_domain);
  EXPECT_EQ(bev([&](auto& p, auto&) { p.k = dm::kKMax * up, p.d_m = 1e-4; }),
            Status::out_of_domain);
  EXPECT_EQ(bev([&](auto& p, auto&) { p.k = 0.0; }), Status::ok);
  // D = 2 k d is the edge: at it accepted, a hair below refused (cancellation ahead).
  EXPECT_EQ(bev([&](auto& p, auto&) { p.D_m = 2 * 1.5 * p.d_m * up; }), Status::ok);
  EXPECT_EQ(bev([&](auto& p, auto&) { p.D_m = 2 * 1.5 * p.d_m * down; }), Status::out_of_domain);
  EXPECT_EQ(bev([&](auto&, auto& m) { m.density_kg_m3 = 20000.0; }), Status::out_of_domain);
  EXPECT_EQ(bev([&](auto&, auto& m) { m.porosity = 0.99; }), Status::out_of_domain);
  EXPECT_EQ(bev([&](auto& p, auto&) {
              p.shape = OrificeShape::slot;
              p.length_m = dm::kLengthMin * down;
            }),
            Status::out_of_domain);

  auto dla = [](auto edit) {
    DlaParams<double> p;  // the paper's case 2: inside
    edit(p);
    const auto c = dla_configure(p);
    return c ? Status::ok : c.error();
  };
  EXPECT_EQ(dla([](auto&) {}), Status::ok);
  EXPECT_EQ(dla([&](auto& p) { p.xi_m = dm::kXiMin * down; }), Status::out_of_domain);
  EXPECT_EQ(dla([&](auto& p) { p.xi_m = dm::kXiMax * up; }), Status::out_of_domain);
  EXPECT_EQ(dla([&](auto& p) { p.xi_m = dm::kXiMax; }), Status::ok);
  EXPECT_EQ(dla([&](auto& p) { p.Q_m2_s = dm::kDlaQMin * down; }), Status::out_of_domain);
  EXPECT_EQ(dla([&](auto& p) { p.Q_m2_s = dm::kDlaQMax * up; }), Status::out_of_domain);
  EXPECT_EQ(dla([&](auto& p) { p.a_m = dm::kOpeningMax * up; }), Status::out_of_domain);
  EXPECT_EQ(dla([&](auto& p) { p.alpha_rad = dm::kAlphaMin * down; }), Status::out_of_domain);
  EXPECT_EQ(dla([&](auto& p) { p.alpha_rad = dm::kAlphaMin; }), Status::ok);
  EXPECT_EQ(dla([&](auto& p) { p.alpha_rad = dm::kAlphaMax * up; }), Status::out_of_domain);
  EXPECT_EQ(dla([&](auto& p) { p.h_m = dm::kLayerMin * down; }), Status::out_of_domain);
  EXPECT_EQ(dla([&](auto& p) { p.h_m = dm::kLayerMax * up; }), Status::out_of_domain);

  auto dose = [](auto edit) {
    double t[2] = {0.0, 10.0}, g[2] = {1.62, 3.71};
    SqrtGravityRate<double> rate{1e-3, 9.81};
    double mass = 0.01, t0 = 0.0;
    edit(t, g, rate, mass, t0);
    GravityProfile<double, 2> p;
    for (int i = 0; i < 2; ++i) EXPECT_EQ(p.push_back(t[i], g[i]), Status::ok);
    const auto r = time_to_deliver(p.view(), rate, mass, t0);
    const bool named = dose_time_domain_violation(p.view(), rate, mass, t0) != nullptr;
    EXPECT_EQ(named, !r && r.error() == Status::out_of_domain);
    return r ? Status::ok : r.error();
  };
  EXPECT_EQ(dose([](auto&...) {}), Status::ok);
  EXPECT_EQ(
      dose([&](auto&, auto&, auto& r, auto&, auto&) { r.rate_ref_kg_s = dm::kDoseRateMin * down; }),
      Status::out_of_domain);
  EXPECT_EQ(dose([&](auto&, auto&, auto& r, auto&, auto&) { r.rate_ref_kg_s = dm::kDoseRateMin; }),
            Status::ok);
  EXPECT_EQ(
      dose([&](auto&, auto&, auto& r, auto&, auto&) { r.rate_ref_kg_s = dm::kDoseRateMax * up; }),
      Status::out_of_domain);
  EXPECT_EQ(dose([&](auto&, auto&, auto& r, auto&, auto&) { r.g_ref_m_s2 = dm::kGMin * down; }),
            Status::out_of_domain);
  EXPECT_EQ(dose([&](auto&, auto&, auto& r, auto&, auto&) { r.g_ref_m_s2 = dm::kGMax * up; }),
            Status::out_of_domain);
  EXPECT_EQ(dose([&](auto&, auto&, auto&, auto& m, auto&) { m = dm::kDoseMassMin * down; }),
            Status::out_of_domain);
  EXPECT_EQ(dose([&](auto&, auto&, auto&, auto& m, auto&) { m = dm::kDoseMassMax * up; }),
            Status::out_of_domain);
  EXPECT_EQ(dose([&](auto&, auto&, auto&, auto& m, auto&) { m = dm::kDoseMassMax; }), Status::ok);
  EXPECT_EQ(dose([&](auto&, auto&, auto&, auto&, auto& t0) { t0 = -dm::kDoseTimeAbsMax * up; }),
            Status::out_of_domain);
  EXPECT_EQ(dose([&](auto& t, auto&, auto&, auto&, auto&) { t[1] = dm::kDoseTimeAbsMax * up; }),
            Status::out_of_domain);
  EXPECT_EQ(dose([&](auto&, auto& g, auto&, auto&, auto&) { g[1] = dm::kGMax * up; }),
            Status::out_of_domain);
  EXPECT_EQ(dose([&](auto&, auto& g, auto&, auto&, auto&) { g[0] = 0.0; }), Status::ok);
}
