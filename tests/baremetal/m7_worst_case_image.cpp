// Bare-metal test image: worst-case Cortex-M7 instructions per call of every per-tick flightlib
// entry point, from constructed worst cases, checked against instruction_budgets.txt by
// instruction_report.py (ctest baremetal.instruction_budgets). Run under QEMU with
// -icount shift=6: every guest instruction advances virtual time by 64 ns and SysTick (25 MHz
// processor clock on MPS2-AN500) ticks 1.6 times per instruction, so the counts are exact to a
// tick and deterministic. Each call is bracketed by SysTick reads; the cost of an empty call
// through the same kind of pointer is subtracted. Prints "wcet <entry> <type> <instructions>".
// Worst cases (the maximum over each set is reported):
//  - models: the envelope sweep of bench/callgrind/run-cortex-m7 (64 points) plus its corners
//    (smallest and largest g, mu, a, d/a near 1, K1 = chi');
//  - time_to_deliver: a 16-point profile with the dose completing in every segment and after the
//    profile, so that each segment's Newton solve (<= 64 steps) and every branch is taken;
//  - FlowTable::eval: a full 64-point table, queries at every interval and outside both ends;
//  - DoseEstimator::update: a full 128-sample window (jam_window_s = 1.26 s at 100 Hz) over a
//    run that flows, jams, resumes, vibrates and carries noise and spikes, so the slope fits,
//    jam/resume tests and the spike gate all run;
//  - codecs: the largest link payload (Telemetry, 58 B) in a space packet, and every link frame.
#include <cmath>
#include <cstdint>
#include <span>

#include "dosekit/flight/beverloo.hpp"
#include "dosekit/flight/crc16.hpp"
#include "dosekit/flight/dla.hpp"
#include "dosekit/flight/dose_estimator.hpp"
#include "dosekit/flight/dose_time.hpp"
#include "dosekit/flight/fixed_point.hpp"
#include "dosekit/flight/flow_table.hpp"
#include "dosekit/flight/gravity_profile.hpp"
#include "dosekit/flight/kirya.hpp"
#include "dosekit/flight/link_frames.hpp"
#include "dosekit/flight/material.hpp"
#include "dosekit/flight/space_packet.hpp"
#include "dosekit/flight/units.hpp"
#include "semihosting.hpp"
#include "systick_bracket.hpp"

namespace fl = dosekit::flight;
namespace sh = dosekit::baremetal;

namespace {

using sh::g_sink;
using sh::opaque;
using sh::sink;

using fl::kG0;

std::uint32_t g_overhead_ticks = 0;  // of one bracketed empty call (the minimum over 64)

/// Instructions of the most expensive of call(0) .. call(n - 1).
template <class Call>
void worst(const char* name, const char* type, int n, Call&& call) {
  std::uint32_t most = 0;
  for (int i = 0; i < n; ++i) {
    const std::uint32_t before = sh::systick_now();
    call(i);
    const std::uint32_t after = sh::systick_now();
    const std::uint32_t ticks = sh::systick_elapsed(before, after);
    if (ticks > most) most = ticks;
  }
  const std::uint32_t net = most > g_overhead_ticks ? most - g_overhead_ticks : 0;
  // instructions = ticks * 40 ns / 64 ns = ticks * 5 / 8, rounded up.
  const std::uint64_t instructions = (static_cast<std::uint64_t>(net) * 5U + 7U) / 8U;
  sh::write("wcet ");
  sh::write(name);
  sh::write(" ");
  sh::write(type);
  sh::write(" ");
  sh::write_unsigned(instructions);
  sh::write("\n");
}

constexpr int kSweep = 64;
constexpr int kCorners = 8;
constexpr int kCases = kSweep + kCorners;

double lerp(double lo, double hi, int i) {
  return lo + (hi - lo) * static_cast<double>(i) / (kSweep - 1);
}

template <class T>
void run_models(const char* type) {
  using fl::from_double;
  static fl::KiryaParams<T> kirya[kCases];
  static fl::BeverlooParams<T> bev[kCases];
  static fl::DlaConfig<T> dla_cfg[kCases];
  static T x0[kCases], t_state[kCases];
  const fl::Material<T> material;
  for (int i = 0; i < kCases; ++i) {
    double g = lerp(0.05 * kG0, 3.0 * kG0, i % kSweep);
    double mu = lerp(0.05, 1.2, (i * 7) % kSweep);
    double a = lerp(0.002, 0.1, (i * 13) % kSweep);
    double d = lerp(1e-5, 3e-3, (i * 29) % kSweep) * (a > 0.004 ? 1.0 : 0.3);
    if (i >= kSweep) {  // corners of the envelope
      const int c = i - kSweep;
      g = (c & 1) != 0 ? 3.0 * kG0 : 0.05 * kG0;
      mu = (c & 2) != 0 ? 1.2 : ((c & 4) != 0 ? 0.678 : 0.05);
      a = (c & 4) != 0 ? 0.1 : 0.002;
      d = (c & 2) != 0 ? std::fmin(0.333 * a, 3e-3) : 1e-5;  // the largest grain a >= 3 d allows
    }
    d = std::fmin(d, 0.333 * a);  // inside the accepted domain (domain.hpp): the full path runs
    kirya[i].g_m_s2 = from_double<T>(g);
    kirya[i].mu = from_double<T>(mu);
    kirya[i].a_m = from_double<T>(a);
    kirya[i].d_m = from_double<T>(d);
    bev[i].g_m_s2 = from_double<T>(g);
    bev[i].D_m = from_double<T>(a + 4.0 * d);
    bev[i].d_m = from_double<T>(d);
    fl::DlaParams<T> dla;
    dla.xi_m = from_double<T>(0.05 + 0.004 * (i % kSweep));
    dla.Q_m2_s = from_double<T>(1e-4 + 5e-5 * (i % kSweep));
    dla.a_m = from_double<T>(a);
    dla.alpha_rad = from_double<T>(0.3 + 0.03 * (i % kSweep));
    dla.h_m = from_double<T>(0.001);
    const fl::Result<fl::DlaConfig<T>> c = fl::dla_configure(dla);
    dla_cfg[i] = c ? *c : fl::DlaConfig<T>{};
    x0[i] = from_double<T>((i % 3 == 0 ? 0.0 : 0.49) * a);
    t_state[i] = from_double<T>(0.01 * i);
  }
  const auto kirya_flow = opaque(&fl::kirya_flow<T>);
  const auto kirya_exit_velocity = opaque(&fl::kirya_exit_velocity<T>);
  const auto beverloo = opaque(&fl::beverloo_mass_rate<T>);
  const auto dla_state = opaque(&fl::dla_state<T>);
  const auto dla_empty_time = opaque(&fl::dla_empty_time<T>);
  worst("kirya_flow", type, kCases, [&](int i) { sink(kirya_flow(kirya[i])); });
  worst("kirya_exit_velocity", type, kCases,
        [&](int i) { sink(kirya_exit_velocity(kirya[i], x0[i])); });
  worst("beverloo_mass_rate", type, kCases, [&](int i) { sink(beverloo(bev[i], material)); });
  worst("dla_state", type, kCases, [&](int i) { sink(dla_state(dla_cfg[i], t_state[i])); });
  worst("dla_empty_time", type, kCases, [&](int i) { sink(dla_empty_time(dla_cfg[i])); });

  // time_to_deliver over a 16-point profile (lunar, Mars, ramps, a zero-g stretch, 2 g0).
  constexpr int kProfile = 16;
  static T t_prof[kProfile], g_prof[kProfile];
  static const double kGp[kProfile] = {9.81, 1.62, 1.62, 3.71, 3.71, 0.0,  0.0, 19.6,
                                       19.6, 5.0,  0.5,  0.5,  12.0, 12.0, 1.0, 1.62};
  for (int k = 0; k < kProfile; ++k) {
    t_prof[k] = from_double<T>(1.5 * k);
    g_prof[k] = from_double<T>(kGp[k]);
  }
  const fl::GravityProfileView<T> profile{t_prof, g_prof};
  const fl::SqrtGravityRate<T> rate{from_double<T>(0.01), from_double<T>(9.81)};
  // Masses from a few grams (first segment) to past the profile's end (0.01 kg/s over ~25 s).
  constexpr int kMasses = 48;
  static T mass[kMasses];
  for (int i = 0; i < kMasses; ++i) mass[i] = from_double<T>(0.0005 + 0.0065 * i);
  const T zero = from_double<T>(0.0);
  const auto time_to_deliver = opaque(&fl::time_to_deliver<T>);
  worst("time_to_deliver(16-point)", type, kMasses,
        [&](int i) { sink(time_to_deliver(profile, rate, mass[i], zero)); });

  // A full 64-point table: rate ~ sqrt(g) with a plateau, g from 0.5 to 20 m/s^2.
  static fl::FlowTable<T, 64> table;
  static double tg[64], tr[64];
  for (int k = 0; k < 64; ++k) {
    tg[k] = 0.5 + 0.31 * k;
    tr[k] = 0.002 * __builtin_sqrt(tg[k]) * (k > 20 && k < 30 ? 0.9 : 1.0) + 0.0001 * (k / 10);
  }
  if (table.configure(tg, tr) != fl::Status::ok) {
    sh::write("FlowTable configure failed\n");
    sh::exit(1);
  }
  constexpr int kQueries = 130;
  static T q[kQueries];
  for (int i = 0; i < kQueries; ++i) q[i] = from_double<T>(0.3 + 0.155 * i);
  const fl::FlowTable<T, 64>* volatile tp = &table;
  worst("FlowTable::eval(64-point)", type, kQueries,
        [&](int i) { g_sink = g_sink + static_cast<std::int32_t>(tp->eval(q[i]).status); });
}

std::uint32_t g_noise = 12345U;
double noise() {  // uniform in [-1, 1), deterministic
  g_noise = g_noise * 1664525U + 1013904223U;
  return static_cast<double>(g_noise >> 8) / 8388608.0 - 1.0;
}

template <class T>
void run_estimator(const char* type) {
  static fl::DoseEstimator<T> estimator;
  fl::DoseConfig<T> cfg;
  const auto prior =
      fl::FlowPrior<T>::sqrt_law(fl::from_double<T>(0.005), fl::from_double<T>(1.62));
  if (!prior) return;
  cfg.prior = *prior;
  cfg.target_mass_kg = fl::from_double<T>(1.0);  // never reached: the run stays in its dose
  cfg.jam_window_s = fl::from_double<T>(1.26);   // the longest settle the tests use; O(1) anyway
  if (estimator.configure(cfg) != fl::Status::ok) {
    sh::write("estimator configure failed\n");
    sh::exit(1);
  }
  // 12 s at 100 Hz: flowing 0-4 s, jammed 4-6 s, resumed 6-9 s with the vibrator, a gravity
  // step at 9 s; load-cell noise 1 g, a spike every 97 ticks.
  constexpr int kTicks = 1200;
  static fl::DoseSample<T> samples[kTicks];
  double m = 0.0;
  for (int k = 0; k < kTicks; ++k) {
    const double t = 0.01 * k;
    const double g = t < 9.0 ? 1.62 : 3.71;
    const bool jammed = t >= 4.0 && t < 6.0;
    if (!jammed) m += 0.01 * 0.005 * __builtin_sqrt(g / 1.62);
    double reading = m + 0.001 * noise();
    if (k % 97 == 96) reading += 0.05;
    samples[k].t_s = fl::from_double<T>(t);
    samples[k].accel_m_s2 = fl::from_double<T>(g + 0.02 * noise());
    samples[k].mass_kg = fl::from_double<T>(reading);
    samples[k].gate_open = true;
    samples[k].vibrator_on = t >= 6.0 && t < 9.0;
  }
  const auto update = opaque(&fl::DoseEstimator<T>::update);
  worst("DoseEstimator::update(jam+spikes)", type, kTicks, [&](int k) {
    g_sink = g_sink + static_cast<std::int32_t>((estimator.*update)(samples[k]));
  });
  // The run must have taken the jam branch (else it is not the worst case it claims to be).
  sh::write("estimator ");
  sh::write(type);
  sh::write(": jams detected ");
  sh::write_unsigned(estimator.estimate().jam_count);
  sh::write("\n");
  if (estimator.estimate().jam_count == 0U) sh::exit(1);
}

void run_codecs() {
  namespace lk = fl::link;
  static std::uint8_t payload[lk::kTelemetrySize];
  static std::uint8_t packet[fl::kPrimaryHeaderSize + lk::kTelemetrySize + fl::kCrcSize];
  lk::Telemetry tm;
  tm.tick = 0xFFFFFFFFU;
  tm.flow_kg_s = 0.005f;
  tm.health = lk::LinkHealth::jammed;
  const auto encode_tm = opaque(
      static_cast<fl::Result<std::size_t> (*)(const lk::Telemetry&, std::span<std::uint8_t>)>(
          &lk::encode));
  worst("link::encode(Telemetry)", "-", 8, [&](int) { sink(encode_tm(tm, std::span(payload))); });
  const auto decode_tm = opaque(&lk::decode_telemetry);
  worst("link::decode_telemetry", "-", 8,
        [&](int) { sink(decode_tm(std::span<const std::uint8_t>(payload))); });
  std::uint8_t sensor[lk::kSensorFrameSize];
  lk::SensorFrame sf;
  sf.flags = lk::kLoadValid | lk::kAccelValid | lk::kGateOpen;
  const auto encode_sf = opaque(
      static_cast<fl::Result<std::size_t> (*)(const lk::SensorFrame&, std::span<std::uint8_t>)>(
          &lk::encode));
  worst("link::encode(SensorFrame)", "-", 8, [&](int) { sink(encode_sf(sf, std::span(sensor))); });
  const auto decode_sf = opaque(&lk::decode_sensor_frame);
  worst("link::decode_sensor_frame", "-", 8,
        [&](int) { sink(decode_sf(std::span<const std::uint8_t>(sensor))); });
  std::uint8_t cmd[lk::kActuatorCommandSize];
  lk::ActuatorCommand ac;
  ac.gate_open = true;
  const auto encode_ac = opaque(
      static_cast<fl::Result<std::size_t> (*)(const lk::ActuatorCommand&, std::span<std::uint8_t>)>(
          &lk::encode));
  worst("link::encode(ActuatorCommand)", "-", 8, [&](int) { sink(encode_ac(ac, std::span(cmd))); });
  const auto decode_ac = opaque(&lk::decode_actuator_command);
  worst("link::decode_actuator_command", "-", 8,
        [&](int) { sink(decode_ac(std::span<const std::uint8_t>(cmd))); });
  std::uint8_t tick[lk::kClockTickSize];
  const auto encode_ct = opaque(
      static_cast<fl::Result<std::size_t> (*)(const lk::ClockTick&, std::span<std::uint8_t>)>(
          &lk::encode));
  worst("link::encode(ClockTick)", "-", 8,
        [&](int) { sink(encode_ct(lk::ClockTick{}, std::span(tick))); });
  const auto decode_ct = opaque(&lk::decode_clock_tick);
  worst("link::decode_clock_tick", "-", 8,
        [&](int) { sink(decode_ct(std::span<const std::uint8_t>(tick))); });

  fl::SpacePacketHeader h;
  h.apid = 0x7FF;
  h.seq_count = 0x3FFF;
  const auto encode = opaque(&fl::encode_space_packet);
  worst("encode_space_packet(58B)", "-", 8,
        [&](int) { sink(encode(h, std::span<const std::uint8_t>(payload), std::span(packet))); });
  const auto decode = opaque(&fl::decode_space_packet);
  static const std::uint16_t apids[] = {0x100, 0x200, 0x300, 0x7FF};
  worst("decode_space_packet(58B)", "-", 8, [&](int) {
    sink(decode(std::span<const std::uint8_t>(packet), std::span<const std::uint16_t>(apids),
                fl::kHilLinkRules));
  });
  const auto crc = opaque(&fl::crc16_ccitt);
  worst("crc16_ccitt(66B)", "-", 8,
        [&](int) { g_sink = g_sink + crc(std::span<const std::uint8_t>(packet), 0xFFFF); });
}

}  // namespace

int main() {
  sh::systick_start();
  g_overhead_ticks = sh::empty_call_ticks(64).least;
  run_models<fl::Fix64>("Fix64");
  run_models<float>("float");
  run_models<double>("double");
  run_estimator<float>("float");
  run_estimator<double>("double");
  run_estimator<fl::Fix64>("Fix64");
  run_codecs();
  sh::write("wcet done\n");
  return 0;
}
