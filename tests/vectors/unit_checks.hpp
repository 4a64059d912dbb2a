// The flightlib unit checks that every target runs: fixed point, CRC-16, space packets, link
// frames, the flow table, the dose estimator and the dose controller. Each check is a named
// expectation reported through check(ok, what); the host's GoogleTest (test_unit_checks.cpp,
// x86-64 and aarch64) and the Cortex-M7 image (tests/baremetal/unit_checks_image.cpp) run the
// same list. These are the behaviours of the host unit tests (tests/flightlib/test_*.cpp,
// tests/hil_sim/test_dose_controller.cpp) that need no heap, file or random-number library.
// Freestanding-safe: no heap, no exceptions, no I/O; floating point only in the float/double
// instantiations under test.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "dosekit/flight/crc16.hpp"
#include "dosekit/flight/dose_controller.hpp"
#include "dosekit/flight/dose_estimator.hpp"
#include "dosekit/flight/fixed_point.hpp"
#include "dosekit/flight/flow_prior.hpp"
#include "dosekit/flight/flow_table.hpp"
#include "dosekit/flight/link_frames.hpp"
#include "dosekit/flight/scalar.hpp"
#include "dosekit/flight/space_packet.hpp"
#include "dosekit/flight/status.hpp"

namespace dosekit::vectors {

namespace unit_detail {

using namespace dosekit::flight;

constexpr double abs_d(double x) noexcept {
  return x < 0.0 ? -x : x;
}
constexpr bool near_rel(double got, double want, double rel) noexcept {
  return abs_d(got - want) <= rel * abs_d(want);
}

template <class Check>
void fixed_point(Check& check) {
  check(Fix64(1).raw() == (std::int64_t{1} << 32), "Fix64(1) is 2^32 raw");
  check(Fix64(-3) * Fix64(2) == Fix64(-6), "Fix64 -3 * 2 == -6");
  check(Fix64(-7) / Fix64(2) == Fix64::from_double(-3.5), "Fix64 -7 / 2 == -3.5");
  check((Fix64(1) / Fix64(3)).raw() == 1431655765, "Fix64 1/3 is round(2^32/3)");
  check(sqrt(Fix64(9)) == Fix64(3), "Fix64 sqrt(9) == 3");
  check(sqrt(Fix64::from_double(0.25)) == Fix64::from_double(0.5), "Fix64 sqrt(0.25) == 0.5");
  check(sqrt(Fix64::from_raw(INT64_MAX)).raw() == 199032864766430, "Fix64 sqrt of the largest");
  check((Fix64::from_double(2.0e9) * Fix64(2)).is_nar(), "Fix64 overflow of * is NaR");
  check((Fix64(1) / Fix64(0)).is_nar(), "Fix64 division by zero is NaR");
  check(sqrt(Fix64(-1)).is_nar(), "Fix64 sqrt of a negative is NaR");
  check((Fix64::nar() * Fix64(0)).is_nar(), "Fix64 NaR propagates through *");
  check((Fix64::nar() + Fix64(1)).is_nar(), "Fix64 NaR propagates through +");
  check(!(-Fix64::from_raw(INT64_MAX)).is_nar(), "Fix64 -INT64_MAX is not NaR");
  check(Fix64::from_double(3.0e9).is_nar(), "Fix64 from_double out of range is NaR");
  check(tan(Fix64::from_double(1.6)).is_nar(), "Fix64 tan beyond pi/2 is NaR");
  check(abs_d(tan(Fix64::from_double(0.5)).to_double() - 0.54630248984379051) < 1e-8,
        "Fix64 tan(0.5)");
}

template <class Check>
void crc16(Check& check) {
  static constexpr std::uint8_t kDigits[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  check(crc16_ccitt(kDigits, 0xFFFF) == 0x29B1, "crc16 check value of 123456789 is 0x29B1");
  check(crc16_ccitt(std::span<const std::uint8_t>(), 0x1234) == 0x1234,
        "crc16 of nothing is the initial value");
  check(crc16_ccitt(std::span(kDigits).subspan(4),
                    crc16_ccitt(std::span(kDigits).first(4), 0xFFFF)) == 0x29B1,
        "crc16 chained over two pieces equals one call");
  std::array<std::uint8_t, 64> data{};
  std::uint32_t s = 1;
  for (std::uint8_t& b : data) {
    s = s * 1664525U + 1013904223U;
    b = static_cast<std::uint8_t>(s >> 24);
  }
  check(crc16_ccitt(data, 0xFFFF) == crc16_ccitt_bitwise(data, 0xFFFF),
        "crc16 table form agrees with the bitwise form");
  const std::uint16_t base = crc16_ccitt(data, 0xFFFF);
  bool every_flip_changes = true;
  for (std::size_t bit = 0; bit < data.size() * 8; ++bit) {
    data[bit / 8] ^= static_cast<std::uint8_t>(1U << (bit % 8));
    every_flip_changes = every_flip_changes && crc16_ccitt(data, 0xFFFF) != base;
    data[bit / 8] ^= static_cast<std::uint8_t>(1U << (bit % 8));
  }
  check(every_flip_changes, "crc16 changes on every single bit flip");
}

template <class Check>
void space_packet(Check& check) {
  // TM, APID 0x123, unsegmented, seq 5, payload 01 02 03 (test_space_packet.cpp's golden).
  static constexpr std::uint8_t kGolden[] = {0x01, 0x23, 0xc0, 0x05, 0x00, 0x04,
                                             0x01, 0x02, 0x03, 0xde, 0x98};
  SpacePacketHeader h;
  h.apid = 0x123;
  h.seq_count = 5;
  static constexpr std::uint8_t kPayload[] = {1, 2, 3};
  std::array<std::uint8_t, 32> out{};
  const Result<std::size_t> n = encode_space_packet(h, kPayload, out);
  bool same = n.has_value() && *n == sizeof kGolden;
  for (std::size_t i = 0; same && i < sizeof kGolden; ++i) same = out[i] == kGolden[i];
  check(same, "space packet encodes the hand-computed golden bytes");
  const Result<DecodedPacket> d = decode_space_packet(kGolden);
  check(d.has_value() && d->header.apid == 0x123 && d->header.seq_count == 5 &&
            d->header.seq_flags == 3 && d->header.data_length == 4 && d->payload.size() == 3 &&
            d->payload[2] == 3 && d->payload.data() == kGolden + kPrimaryHeaderSize,
        "space packet decodes the golden packet field by field");
  std::array<std::uint8_t, sizeof kGolden> bad{};
  for (std::size_t i = 0; i < bad.size(); ++i) bad[i] = kGolden[i];
  bad[7] ^= 0x10;
  const Result<DecodedPacket> crc = decode_space_packet(bad);
  check(!crc && crc.error() == Status::bad_crc, "space packet with a flipped bit is bad_crc");
  const Result<DecodedPacket> shorter = decode_space_packet(std::span(kGolden).first(7));
  check(!shorter && shorter.error() == Status::malformed, "short space packet is malformed");
  for (std::size_t i = 0; i < bad.size(); ++i) bad[i] = kGolden[i];
  bad[0] |= 0x20;  // version 1
  const Result<DecodedPacket> version = decode_space_packet(bad);
  check(!version && version.error() == Status::malformed,
        "space packet with a non-zero version is malformed");
  static constexpr std::uint16_t kOther[] = {0x100, 0x200};
  const Result<DecodedPacket> apid = decode_space_packet(kGolden, kOther);
  check(!apid && apid.error() == Status::unknown_apid, "space packet APID filter rejects");
  h.apid = 0x800;
  const Result<std::size_t> range = encode_space_packet(h, kPayload, out);
  check(!range && range.error() == Status::invalid_parameter,
        "space packet encode rejects an 12-bit APID");
  h.apid = 0x123;
  const Result<std::size_t> small = encode_space_packet(h, kPayload, std::span(out).first(10));
  check(!small && small.error() == Status::buffer_too_small,
        "space packet encode reports a small buffer");
}

template <class Check>
void link_frames(Check& check) {
  namespace lk = dosekit::flight::link;
  lk::SensorFrame f;
  f.tick = 77;
  f.t_ms = 770;
  f.accel_m_s2 = 3.71f;
  f.load_kg = 0.0125f;
  f.flags = lk::kAccelValid | lk::kLoadValid | lk::kGateOpen;
  std::array<std::uint8_t, lk::kSensorFrameSize> fb{};
  const Result<std::size_t> fn = lk::encode(f, fb);
  const Result<lk::SensorFrame> f2 = lk::decode_sensor_frame(fb);
  check(fn.has_value() && *fn == lk::kSensorFrameSize && f2.has_value() && f2->tick == 77 &&
            f2->t_ms == 770 && f2->accel_m_s2 == 3.71f && f2->load_kg == 0.0125f &&
            f2->flags == f.flags,
        "link SensorFrame round-trips");
  check(fb[0] == 0 && fb[1] == 0 && fb[2] == 0 && fb[3] == 77, "link fields are big-endian");
  const Result<lk::SensorFrame> cut = lk::decode_sensor_frame(std::span(fb).first(16));
  check(!cut && cut.error() == Status::malformed, "link SensorFrame of the wrong size");
  lk::Telemetry t;
  t.tick = 9;
  t.flow_kg_s = 1.25e-3f;
  t.health = lk::LinkHealth::jammed;
  t.packets_rejected = 7;
  std::array<std::uint8_t, lk::kTelemetrySize> tb{};
  const Result<std::size_t> tn = lk::encode(t, tb);
  const Result<lk::Telemetry> t2 = lk::decode_telemetry(tb);
  check(tn.has_value() && t2.has_value() && t2->tick == 9 && t2->flow_kg_s == 1.25e-3f &&
            t2->health == lk::LinkHealth::jammed && t2->packets_rejected == 7,
        "link Telemetry round-trips");
  {
    // Golden bytes, written by hand from the layout; the time-fault counters are octets 42..57.
    lk::Telemetry g;
    g.tick = 0x01020304U;
    g.t_ms = 0x0A0B0C0DU;
    g.flow_kg_s = 1.0f;              // 0x3F800000
    g.flow_sigma_kg_s = -2.0f;       // 0xC0000000
    g.mass_kg = 0.5f;                // 0x3F000000
    g.time_to_dose_s = 2.0f;         // 0x40000000
    g.time_to_dose_sigma_s = 0.25f;  // 0x3E800000
    g.health = lk::LinkHealth::jammed;
    g.flags = lk::kTtdValid | lk::kDoseDone;
    g.frames_accepted = 0x11121314U;
    g.packets_rejected = 0x21222324U;
    g.stale_steps = 0x31323334U;
    g.time_invalid = 0x41424344U;
    g.time_backwards = 0x51525354U;
    g.time_jumps = 0x61626364U;
    g.time_rebases = 0x71727374U;
    constexpr std::array<std::uint8_t, 58> golden = {
        0x01, 0x02, 0x03, 0x04, 0x0A, 0x0B, 0x0C, 0x0D, 0x3F, 0x80, 0x00, 0x00, 0xC0, 0x00, 0x00,
        0x00, 0x3F, 0x00, 0x00, 0x00, 0x40, 0x00, 0x00, 0x00, 0x3E, 0x80, 0x00, 0x00, 0x02, 0x05,
        0x11, 0x12, 0x13, 0x14, 0x21, 0x22, 0x23, 0x24, 0x31, 0x32, 0x33, 0x34, 0x41, 0x42, 0x43,
        0x44, 0x51, 0x52, 0x53, 0x54, 0x61, 0x62, 0x63, 0x64, 0x71, 0x72, 0x73, 0x74};
    std::array<std::uint8_t, lk::kTelemetrySize> gb{};
    const Result<std::size_t> gn = lk::encode(g, gb);
    const Result<lk::Telemetry> g2 = lk::decode_telemetry(golden);
    check(gn.has_value() && *gn == golden.size() && gb == golden, "link Telemetry golden bytes");
    check(g2.has_value() && g2->time_invalid == 0x41424344U && g2->time_backwards == 0x51525354U &&
              g2->time_jumps == 0x61626364U && g2->time_rebases == 0x71727374U,
          "link Telemetry time-fault counters decode");
  }
  lk::ActuatorCommand c;
  c.tick = 5;
  c.gate_open = true;
  c.dose_done = true;
  std::array<std::uint8_t, lk::kActuatorCommandSize> cb{};
  const Result<std::size_t> cn = lk::encode(c, cb);
  const Result<lk::ActuatorCommand> c2 = lk::decode_actuator_command(cb);
  check(cn.has_value() && c2.has_value() && c2->tick == 5 && c2->gate_open && !c2->vibrator_on &&
            c2->dose_done,
        "link ActuatorCommand round-trips");
  std::array<std::uint8_t, 4> tiny{};
  const Result<std::size_t> none = lk::encode(f, tiny);
  check(!none && none.error() == Status::buffer_too_small, "link encode reports a small buffer");
  check(lk::seq_newer(1, 0x3FFF) && !lk::seq_newer(5, 5) && !lk::seq_newer(0, 0x2000),
        "link 14-bit sequence counts wrap");
}

template <class T, class Check>
void flow_table(Check& check) {
  FlowTable<T, 8> t;
  static constexpr double kG2[] = {1.0, 3.0}, kR2[] = {0.01, 0.03};
  check(t.configure(kG2, kR2) == Status::ok, "flow table of two points configures");
  const Sampled<T> mid = t.eval(from_double<T>(2.0));
  check(mid.status == Status::ok && near_rel(to_double(mid.value), 0.02, 1e-6),
        "flow table of two points is the straight line");
  static constexpr double kG[] = {1.0, 2.0, 4.0}, kR[] = {0.01, 0.02, 0.03};
  check(t.configure(kG, kR) == Status::ok, "flow table of three points configures");
  const Sampled<T> below = t.eval(from_double<T>(0.5));
  const Sampled<T> above = t.eval(from_double<T>(100.0));
  check(below.status == Status::out_of_domain && near_rel(to_double(below.value), 0.01, 1e-6) &&
            above.status == Status::out_of_domain && near_rel(to_double(above.value), 0.03, 1e-6),
        "flow table clamps outside its range with out_of_domain");
  check(t.eval(from_double<T>(4.0)).status == Status::ok, "flow table end node is inside");
  bool monotone = true;
  double last = 0.0;
  for (int i = 0; i <= 60; ++i) {
    const double v = to_double(t.eval(from_double<T>(1.0 + 0.05 * i)).value);
    monotone = monotone && v >= last - 1e-9;
    last = v;
  }
  check(monotone, "flow table never decreases between increasing nodes");
  static constexpr double kDup[] = {1.0, 2.0, 2.0}, kDown[] = {1.0, 3.0, 2.0};
  check(t.configure(kDup, kR) == Status::invalid_parameter, "flow table refuses a repeated g");
  check(t.configure(kDown, kR) == Status::invalid_parameter, "flow table refuses a decreasing g");
  check(!t.configured() && t.eval(from_double<T>(2.0)).status == Status::invalid_parameter,
        "flow table refused stays unconfigured");
  // A view not made by FlowTable::view(): a prior must refuse a repeated or decreasing g.
  static const T kX[] = {from_double<T>(1.0), from_double<T>(2.0), from_double<T>(2.0)};
  static const T kRev[] = {from_double<T>(2.0), from_double<T>(1.0)};
  static const T kY[] = {from_double<T>(0.01), from_double<T>(0.02), from_double<T>(0.03)};
  const std::span<const T> y2 = std::span(kY).first(2);
  const FlowTableView<T> increasing{std::span(kX).first(2), y2, y2};
  const FlowTableView<T> repeated{std::span(kX), std::span(kY), std::span(kY)};
  const FlowTableView<T> decreasing{std::span(kRev), y2, y2};
  check(FlowPrior<T>::table(increasing).has_value(), "flow prior accepts an increasing view");
  check(!FlowPrior<T>::table(repeated).has_value(), "flow prior refuses a view with a repeated g");
  check(!FlowPrior<T>::table(decreasing).has_value(),
        "flow prior refuses a view with a decreasing g");
  static constexpr double kG9[] = {1, 2, 3, 4, 5, 6, 7, 8, 9};
  check(t.configure(kG9, kG9) == Status::capacity_exceeded, "flow table capacity is enforced");
}

/// Noise-free log of a constant 5 g/s flow at Mars gravity from t = 0.5 s, stopped (jammed)
/// from t_jam_s on; the estimator's prior is the exact flow.
template <class T>
DoseSample<T> estimator_sample(int k, double t_jam_s) {
  const double t = 0.01 * k;
  const double flow = 0.005;
  const double t_flow = t < 0.5 ? 0.0 : ((t < t_jam_s ? t : t_jam_s) - 0.5);
  DoseSample<T> s;
  s.t_s = static_cast<T>(t);
  s.accel_m_s2 = static_cast<T>(3.71);
  s.mass_kg = static_cast<T>(flow * t_flow);
  s.gate_open = t >= 0.5;
  return s;
}

template <class T, class Check>
void estimator(Check& check) {
  static DoseEstimator<T> e;
  typename DoseEstimator<T>::Sample s0{};
  check(e.update(s0) == Status::not_configured, "estimator update before configure");
  DoseConfig<T> cfg;
  const Result<FlowPrior<T>> prior =
      FlowPrior<T>::sqrt_law(static_cast<T>(0.005), static_cast<T>(3.71));
  check(prior.has_value(), "estimator sqrt-law prior");
  if (!prior) return;
  cfg.prior = *prior;
  cfg.target_mass_kg = static_cast<T>(0.02);
  cfg.mass_sigma_kg = static_cast<T>(1e-4);
  DoseConfig<T> bad = cfg;
  bad.tick_s = static_cast<T>(-1);
  check(e.configure(bad) == Status::invalid_parameter, "estimator rejects a negative tick");
  check(e.configure(cfg) == Status::ok, "estimator configures");
  // 3 s of flow: the flow estimate and the completion time (0.5 + 0.02 / 0.005 = 4.5 s).
  bool all_ok = true;
  for (int k = 0; k <= 350; ++k)
    all_ok = all_ok && e.update(estimator_sample<T>(k, 1e9)) == Status::ok;
  check(all_ok, "estimator accepts a clean log");
  const DoseEstimate<T>& est = e.estimate();
  check(near_rel(static_cast<double>(est.flow_kg_s), 0.005, 0.02), "estimator flow within 2 %");
  check(est.t_done_valid && near_rel(static_cast<double>(est.t_done_s), 4.5, 0.01),
        "estimator completion time within 1 %");
  check(est.health == DoseHealth::nominal, "estimator health nominal while flowing");
  // A sample whose time does not advance is rejected without touching the state.
  const T mass_before = est.mass_kg;
  check(e.update(estimator_sample<T>(350, 1e9)) != Status::ok, "estimator rejects a repeated time");
  check(e.estimate().mass_kg == mass_before, "estimator state unchanged by a rejected sample");
  DoseSample<T> nan_mass = estimator_sample<T>(351, 1e9);
  nan_mass.mass_kg = static_cast<T>(__builtin_nan(""));
  check(e.update(nan_mass) == Status::implausible_input, "estimator flags a NaN mass");
  // Flow stops at 3.6 s: jam flagged within 1 s.
  check(e.configure(cfg) == Status::ok, "estimator reconfigures");
  double t_jam_flag = -1.0;
  for (int k = 0; k <= 500 && t_jam_flag < 0.0; ++k) {
    (void)e.update(estimator_sample<T>(k, 3.6));
    if (e.estimate().health == DoseHealth::jammed) t_jam_flag = 0.01 * k;
  }
  check(t_jam_flag >= 3.6 && t_jam_flag <= 4.6, "estimator flags a stopped flow within 1 s");
}

template <class T, class Check>
void controller(Check& check) {
  DoseController<T> c;
  typename DoseController<T>::Input in;
  const Result<DoseCommand> before = c.update(in);
  check(!before && before.error() == Status::not_configured, "controller update before configure");
  typename DoseController<T>::Config cfg;
  check(c.configure(cfg) == Status::invalid_parameter, "controller rejects a zero dose");
  cfg.dose_mass_kg = T(0.01);
  cfg.close_lead_s = T(0.5);
  check(c.configure(cfg) == Status::invalid_parameter, "controller requires a dose timeout");
  cfg.dose_timeout_s = T(60);
  check(c.configure(cfg) == Status::ok, "controller configures");
  in.estimate_valid = true;
  in.flow_kg_s = T(0.001);
  in.delivered_mass_kg = T(0.0094);
  const Result<DoseCommand> open = c.update(in);
  check(open && open->gate_open && !open->done, "controller opens below the dose");
  in.t_s = T(0.1);
  in.delivered_mass_kg = T(0.0096);  // + 0.001 * 0.5 >= 0.01
  const Result<DoseCommand> closed = c.update(in);
  check(closed && !closed->gate_open && closed->done, "controller closes ahead by flow x lead");
  in.t_s = T(0.2);
  in.delivered_mass_kg = T(0.0);
  const Result<DoseCommand> after = c.update(in);
  check(after && !after->gate_open && after->done, "controller done is final");
  in.t_s = T(0.1);
  const Result<DoseCommand> back = c.update(in);
  check(!back && back.error() == Status::invalid_parameter, "controller rejects time going back");
  check(c.configure(cfg) == Status::ok, "controller reconfigures");
  in.delivered_mass_kg = T(0.0);
  in.jammed = true;
  bool on_first = false, off_in_pause = false;
  for (int k = 0; k <= 20; ++k) {  // pulse 1 s, pause 0.5 s, steps of 0.1 s
    in.t_s = static_cast<T>(0.1 * k);
    const Result<DoseCommand> r = c.update(in);
    if (k == 0) on_first = r && r->vibrator_on && r->gate_open;
    if (k == 12) off_in_pause = r && !r->vibrator_on;
  }
  check(on_first && off_in_pause && c.vibrator_pulses() == 2U,
        "controller pulses the vibrator while jammed");
}

}  // namespace unit_detail

/// Runs every unit check; check(bool ok, const char* what) is called once per expectation.
template <class Check>
void run_unit_checks(Check&& check) {
  namespace u = unit_detail;
  u::fixed_point(check);
  u::crc16(check);
  u::space_packet(check);
  u::link_frames(check);
  u::flow_table<float>(check);
  u::flow_table<double>(check);
  u::flow_table<flight::Fix64>(check);
  u::estimator<float>(check);
  u::estimator<double>(check);
  u::controller<float>(check);
  u::controller<double>(check);
}

}  // namespace dosekit::vectors
