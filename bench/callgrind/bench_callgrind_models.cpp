// Instruction-count workload for valgrind --tool=callgrind (bench/callgrind/run): calls every
// flightlib entry point for float, double and Fix64 over inputs spread across the operating
// envelope (g 0.05-3 g0, mu 0.05-1.2, a 2-100 mm, d 10 um-3 mm). Calls go through volatile
// function pointers, so each entry point runs as its out-of-line flightlib instantiation and
// callgrind can attribute its inclusive cost and call count to it by name. Prints nothing
// useful itself (a checksum, so the work cannot be optimised away); run.sh prints the table.
#include <cmath>
#include <cstdio>

#include "dosekit/flight/beverloo.hpp"
#include "dosekit/flight/dla.hpp"
#include "dosekit/flight/dose_estimator.hpp"
#include "dosekit/flight/dose_time.hpp"
#include "dosekit/flight/fixed_point.hpp"
#include "dosekit/flight/gravity_profile.hpp"
#include "dosekit/flight/kirya.hpp"
#include "dosekit/flight/material.hpp"
#include "dosekit/flight/units.hpp"

namespace fl = dosekit::flight;

namespace {

constexpr int kPoints = 64;  // input sets per entry point
constexpr int kRepeats = 4;  // passes over them
using dosekit::flight::kG0;

template <class F>
F opaque(F f) {
  F volatile p = f;
  return p;
}

// Linear grid over [lo, hi]: spans the envelope, which is all instruction counts need.
double lerp(double lo, double hi, int i) {
  return lo + (hi - lo) * static_cast<double>(i) / (kPoints - 1);
}

double g_checksum = 0.0;

template <class R>
void sink(const R& r) {
  g_checksum += r.has_value() ? 1.0 : 0.5;
}

template <class T>
void run_models() {
  using fl::from_double;
  fl::KiryaParams<T> kirya[kPoints];
  fl::BeverlooParams<T> bev[kPoints];
  fl::DlaParams<T> dla[kPoints];
  fl::DlaConfig<T> dla_cfg[kPoints];
  fl::Material<T> material;
  for (int i = 0; i < kPoints; ++i) {
    const double g = lerp(0.05 * kG0, 3.0 * kG0, i);
    const double mu = lerp(0.05, 1.2, (i * 7) % kPoints);
    const double a = lerp(0.002, 0.1, (i * 13) % kPoints);
    const double d = std::fmin(lerp(1e-5, 3e-3, (i * 29) % kPoints) * (a > 0.004 ? 1.0 : 0.3),
                               0.333 * a);  // a >= 3 d: inside the accepted domain (domain.hpp)
    kirya[i].g_m_s2 = from_double<T>(g);
    kirya[i].mu = from_double<T>(mu);
    kirya[i].a_m = from_double<T>(a);
    kirya[i].d_m = from_double<T>(d);
    bev[i].g_m_s2 = from_double<T>(g);
    bev[i].D_m = from_double<T>(a + 4.0 * d);
    bev[i].d_m = from_double<T>(d);
    dla[i].xi_m = from_double<T>(0.05 + 0.004 * i);
    dla[i].Q_m2_s = from_double<T>(1e-4 + 5e-5 * i);
    dla[i].a_m = from_double<T>(a);
    dla[i].alpha_rad = from_double<T>(0.3 + 0.028 * i);  // up to 2.06 rad: inside 2 pi/3
    dla[i].h_m = from_double<T>(0.001);
    const fl::Result<fl::DlaConfig<T>> c = fl::dla_configure(dla[i]);
    dla_cfg[i] = c ? *c : fl::DlaConfig<T>{};
  }
  const T t_prof[4] = {from_double<T>(0.0), from_double<T>(2.0), from_double<T>(4.0),
                       from_double<T>(6.0)};
  const T g_prof[4] = {from_double<T>(9.81), from_double<T>(1.62), from_double<T>(1.62),
                       from_double<T>(19.6)};
  const fl::GravityProfileView<T> profile{t_prof, g_prof};
  const fl::SqrtGravityRate<T> rate{from_double<T>(0.01), from_double<T>(9.81)};

  const auto kirya_flow = opaque(&fl::kirya_flow<T>);
  const auto kirya_exit_velocity = opaque(&fl::kirya_exit_velocity<T>);
  const auto beverloo = opaque(&fl::beverloo_mass_rate<T>);
  const auto dla_configure = opaque(&fl::dla_configure<T>);
  const auto dla_state = opaque(&fl::dla_state<T>);
  const auto dla_empty_time = opaque(&fl::dla_empty_time<T>);
  const auto time_to_deliver = opaque(&fl::time_to_deliver<T>);
  for (int rep = 0; rep < kRepeats; ++rep) {
    for (int i = 0; i < kPoints; ++i) {
      sink(kirya_flow(kirya[i]));
      sink(kirya_exit_velocity(kirya[i], from_double<T>(0.0)));
      sink(beverloo(bev[i], material));
      sink(dla_configure(dla[i]));
      sink(dla_state(dla_cfg[i], from_double<T>(0.01 * i)));
      sink(dla_empty_time(dla_cfg[i]));
      sink(time_to_deliver(profile, rate, from_double<T>(0.001 + 0.0005 * i), from_double<T>(0.0)));
    }
  }
}

// One estimator tick (T = float, double: the estimator's instantiations): a steady flow at
// lunar gravity, load cell rising 1 g/s, 100 Hz.
template <class T>
void run_estimator() {
  using Estimator = fl::DoseEstimator<T>;
  static Estimator estimator;  // large (window of 128 samples): static, not on the stack
  typename Estimator::Config cfg;
  const auto prior = fl::FlowPrior<T>::sqrt_law(static_cast<T>(0.001), static_cast<T>(1.62));
  if (!prior) return;
  cfg.prior = *prior;
  if (estimator.configure(cfg) != fl::Status::ok) return;
  const auto update = opaque(&Estimator::update);
  for (int k = 0; k < kPoints * kRepeats; ++k) {
    fl::DoseSample<T> s;
    s.t_s = static_cast<T>(0.01 * k);
    s.accel_m_s2 = static_cast<T>(1.62);
    s.mass_kg = static_cast<T>(0.001 * 0.01 * k);
    s.gate_open = true;
    g_checksum += static_cast<double>((estimator.*update)(s) == fl::Status::ok);
  }
}

}  // namespace

int main() {
  run_models<float>();
  run_models<double>();
  run_models<fl::Fix64>();
  run_estimator<float>();
  run_estimator<double>();
  std::printf("checksum %.1f\n", g_checksum);
  return 0;
}
