// Benchmark image (not a test): instructions per call of each flightlib entry point on the
// Cortex-M7, run by bench/callgrind/run-cortex-m7 under QEMU with -icount shift=6, where each
// guest instruction advances virtual time by 64 ns and SysTick (processor clock, 25 MHz on
// MPS2-AN500) therefore ticks 1.6 times per instruction. Each call is bracketed by SysTick
// reads; the cost of an empty call through the same kind of pointer is subtracted.
// Same workload as bench/callgrind/bench_callgrind_models.cpp (inputs across the envelope).
#include <cmath>
#include <cstdint>

#include "dosekit/flight/beverloo.hpp"
#include "dosekit/flight/dla.hpp"
#include "dosekit/flight/dose_estimator.hpp"
#include "dosekit/flight/dose_time.hpp"
#include "dosekit/flight/fixed_point.hpp"
#include "dosekit/flight/gravity_profile.hpp"
#include "dosekit/flight/kirya.hpp"
#include "dosekit/flight/material.hpp"
#include "dosekit/flight/units.hpp"
#include "semihosting.hpp"
#include "systick_bracket.hpp"

namespace fl = dosekit::flight;
namespace sh = dosekit::baremetal;

namespace {

using sh::g_sink;
using sh::opaque;
using sh::sink;

constexpr int kPoints = 64;
using dosekit::flight::kG0;

double lerp(double lo, double hi, int i) {
  return lo + (hi - lo) * static_cast<double>(i) / (kPoints - 1);
}

std::uint64_t g_overhead_ticks = 0;  // of one bracketed empty call

template <class Call>
void measure(const char* name, const char* type, Call&& call) {
  std::uint64_t ticks = 0;
  for (int i = 0; i < kPoints; ++i) {
    const std::uint32_t before = sh::systick_now();
    call(i);
    const std::uint32_t after = sh::systick_now();
    ticks += sh::systick_elapsed(before, after);
  }
  const std::uint64_t net =
      ticks > g_overhead_ticks * kPoints ? ticks - g_overhead_ticks * kPoints : 0;
  // instructions = ticks * 40 ns / 64 ns (shift 6) = ticks * 5 / 8; per call, rounded.
  const std::uint64_t per_call = (net * 5U + 4U * kPoints) / (8U * kPoints);
  sh::write("| ");
  sh::write(name);
  sh::write(" | ");
  sh::write(type);
  sh::write(" | ");
  sh::write_unsigned(per_call);
  sh::write(" |\n");
}

template <class T>
void run_models(const char* type) {
  using fl::from_double;
  static fl::KiryaParams<T> kirya[kPoints];
  static fl::BeverlooParams<T> bev[kPoints];
  static fl::DlaParams<T> dla[kPoints];
  static fl::DlaConfig<T> dla_cfg[kPoints];
  static T x0[kPoints], t_state[kPoints], mass[kPoints];
  const fl::Material<T> material;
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
    x0[i] = from_double<T>(0.0);
    t_state[i] = from_double<T>(0.01 * i);
    mass[i] = from_double<T>(0.001 + 0.0005 * i);
  }
  static const T t_prof[4] = {from_double<T>(0.0), from_double<T>(2.0), from_double<T>(4.0),
                              from_double<T>(6.0)};
  static const T g_prof[4] = {from_double<T>(9.81), from_double<T>(1.62), from_double<T>(1.62),
                              from_double<T>(19.6)};
  const fl::GravityProfileView<T> profile{t_prof, g_prof};
  const fl::SqrtGravityRate<T> rate{from_double<T>(0.01), from_double<T>(9.81)};
  const T zero = from_double<T>(0.0);

  const auto kirya_flow = opaque(&fl::kirya_flow<T>);
  const auto kirya_exit_velocity = opaque(&fl::kirya_exit_velocity<T>);
  const auto beverloo = opaque(&fl::beverloo_mass_rate<T>);
  const auto dla_configure = opaque(&fl::dla_configure<T>);
  const auto dla_state = opaque(&fl::dla_state<T>);
  const auto dla_empty_time = opaque(&fl::dla_empty_time<T>);
  const auto time_to_deliver = opaque(&fl::time_to_deliver<T>);
  measure("kirya_flow", type, [&](int i) { sink(kirya_flow(kirya[i])); });
  measure("kirya_exit_velocity", type, [&](int i) { sink(kirya_exit_velocity(kirya[i], x0[i])); });
  measure("beverloo_mass_rate", type, [&](int i) { sink(beverloo(bev[i], material)); });
  measure("dla_configure", type, [&](int i) { sink(dla_configure(dla[i])); });
  measure("dla_state", type, [&](int i) { sink(dla_state(dla_cfg[i], t_state[i])); });
  measure("dla_empty_time", type, [&](int i) { sink(dla_empty_time(dla_cfg[i])); });
  measure("time_to_deliver (4-point profile)", type,
          [&](int i) { sink(time_to_deliver(profile, rate, mass[i], zero)); });
}

[[gnu::noinline]] fl::Fix64 fix_mul(fl::Fix64 a, fl::Fix64 b) {
  return a * b;
}
[[gnu::noinline]] fl::Fix64 fix_div(fl::Fix64 a, fl::Fix64 b) {
  return a / b;
}
[[gnu::noinline]] fl::Fix64 fix_sqrt(fl::Fix64 a, fl::Fix64) {
  return sqrt(a);
}

/// The Fix64 operations alone, on operands from 1e-5 to 3e3 (the models' magnitudes).
void run_fix64_ops() {
  static fl::Fix64 a[kPoints], b[kPoints];
  for (int i = 0; i < kPoints; ++i) {
    a[i] = fl::Fix64::from_double(1e-5 * __builtin_pow(3e8, static_cast<double>(i) / kPoints));
    b[i] = fl::Fix64::from_double(
        3e3 * __builtin_pow(3e-8, static_cast<double>(i * 7 % kPoints) / kPoints));
  }
  const auto mul = opaque(&fix_mul);
  const auto div = opaque(&fix_div);
  const auto root = opaque(&fix_sqrt);
  measure("Fix64 operator*", "Fix64",
          [&](int i) { g_sink = g_sink + static_cast<std::int32_t>(mul(a[i], b[i]).raw()); });
  measure("Fix64 operator/", "Fix64",
          [&](int i) { g_sink = g_sink + static_cast<std::int32_t>(div(a[i], b[i]).raw()); });
  measure("sqrt(Fix64)", "Fix64",
          [&](int i) { g_sink = g_sink + static_cast<std::int32_t>(root(a[i], b[i]).raw()); });
}

template <class T>
void run_estimator(const char* type) {
  static fl::DoseEstimator<T> estimator;
  fl::DoseConfig<T> cfg;
  const auto prior = fl::FlowPrior<T>::sqrt_law(static_cast<T>(0.001), static_cast<T>(1.62));
  if (!prior) return;
  cfg.prior = *prior;
  if (estimator.configure(cfg) != fl::Status::ok) return;
  const auto update = opaque(&fl::DoseEstimator<T>::update);
  static fl::DoseSample<T> samples[kPoints];
  for (int k = 0; k < kPoints; ++k) {
    samples[k].t_s = static_cast<T>(0.01 * k);
    samples[k].accel_m_s2 = static_cast<T>(1.62);
    samples[k].mass_kg = static_cast<T>(0.001 * 0.01 * k);
    samples[k].gate_open = true;
  }
  measure("DoseEstimator::update (one tick)", type, [&](int k) {
    g_sink = g_sink + static_cast<std::int32_t>((estimator.*update)(samples[k]));
  });
}

}  // namespace

int main() {
  sh::systick_start();
  g_overhead_ticks = sh::empty_call_ticks(kPoints).mean;
  sh::write("| entry point | type | Cortex-M7 instructions/call |\n|---|---|---:|\n");
  run_models<float>("float");
  run_models<double>("double");
  run_models<fl::Fix64>("Fix64");
  run_fix64_ops();
  run_estimator<float>("float");
  run_estimator<double>("double");
  return 0;
}
