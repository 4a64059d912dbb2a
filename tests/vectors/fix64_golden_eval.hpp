// The golden-vector workload of the integer-exact parts of flightlib: Fix64 arithmetic, every
// model in Fix64 on the shared vectors' inputs (flight_vectors.hpp), the flow table in Fix64,
// the dose estimator in Fix64 on a synthetic dose with a jam, and the codecs (CRC-16, space
// packets, link frames). eval_golden(emit) calls
// emit(label, value) once per result, in a fixed order; gen_fix64_golden writes the sequence
// on the host into fix64_golden.hpp, and check_golden() (fix64_golden_check.hpp) compares it
// value for value on x86-64, aarch64 and the Cortex-M7. Every value is an integer (a Fix64
// raw value, a status code, a byte count or a CRC), so the comparison is exact.
// Freestanding-safe: no heap, no exceptions, no I/O, no floating point outside from_double.
#pragma once

#include <array>
#include <cstddef>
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
#include "dosekit/flight/scalar.hpp"
#include "dosekit/flight/space_packet.hpp"
#include "dosekit/flight/status.hpp"
#include "flight_vectors.hpp"

namespace dosekit::vectors {

namespace golden_detail {

/// 64-bit LCG (Knuth MMIX constants): the same sequence on every target.
struct Lcg64 {
  std::uint64_t s = 0x9E3779B97F4A7C15ULL;
  constexpr std::uint64_t next() noexcept {
    s = s * 6364136223846793005ULL + 1442695040888963407ULL;
    return s;
  }
};

using flight::Fix64;
using flight::Result;
using flight::Status;

constexpr std::int64_t status_code(Status s) noexcept {
  return static_cast<std::int64_t>(s);
}

template <class Emit>
void emit_fix(Emit& emit, const char* label, Fix64 x) {
  emit(label, x.raw());
}

/// Status first (0 = ok), then the value when ok.
template <class Emit>
void emit_result(Emit& emit, const char* label, const Result<Fix64>& r) {
  emit(label, r ? 0 : status_code(r.error()));
  if (r) emit(label, r->raw());
}

template <class Emit>
void arithmetic(Emit& emit) {
  Lcg64 rng;
  for (int i = 0; i < 96; ++i) {
    // Magnitudes spread over the whole range: raw values shifted right by 1..63 bits.
    const std::uint64_t ra = rng.next();
    const std::uint64_t rb = rng.next();
    auto a = static_cast<std::int64_t>(ra >> (1 + (ra & 63u) % 63));
    auto b = static_cast<std::int64_t>(rb >> (1 + (rb & 63u) % 63));
    if ((ra >> 7) & 1u) a = -a;
    if ((rb >> 9) & 1u) b = -b;
    const Fix64 fa = Fix64::from_raw(a);
    const Fix64 fb = Fix64::from_raw(b);
    emit_fix(emit, "Fix64 a * b", fa * fb);
    emit_fix(emit, "Fix64 a / b", fa / fb);
    emit_fix(emit, "Fix64 sqrt |a|", sqrt(abs(fa)));
  }
  for (int i = -15; i <= 15; ++i) {
    emit_fix(emit, "Fix64 tan", flight::tan(Fix64::from_double(0.1 * i)));
  }
}

template <class Emit>
void models(Emit& emit) {
  using namespace dosekit::flight;
  using T = Fix64;
  for (const KiryaVector& v : kKiryaVectors) {
    KiryaParams<T> p;
    p.g_m_s2 = from_double<T>(v.g_m_s2);
    p.mu = from_double<T>(v.mu);
    p.a_m = from_double<T>(v.a_m);
    p.d_m = from_double<T>(v.d_m);
    p.kappa = from_double<T>(v.kappa);
    p.k2 = from_double<T>(v.k2);
    const Result<KiryaFlow<T>> f = kirya_flow(p);
    emit("kirya_flow status", f ? 0 : status_code(f.error()));
    if (f) {
      emit_fix(emit, "kirya_flow K1", f->K1);
      emit_fix(emit, "kirya_flow chi", f->chi);
      emit_fix(emit, "kirya_flow zeta", f->zeta);
      emit_fix(emit, "kirya_flow h_c", f->h_c_m);
      emit_fix(emit, "kirya_flow Q", f->Q_m2_s);
    }
    emit_result(emit, "kirya_exit_velocity", kirya_exit_velocity(p, from_double<T>(v.x_m)));
  }
  for (const BeverlooVector& v : kBeverlooVectors) {
    BeverlooParams<T> p;
    p.g_m_s2 = from_double<T>(v.g_m_s2);
    p.D_m = from_double<T>(v.D_m);
    p.d_m = from_double<T>(v.d_m);
    p.C = from_double<T>(v.C);
    p.k = from_double<T>(v.k);
    p.shape = v.shape == 0 ? OrificeShape::circle
                           : (v.shape == 1 ? OrificeShape::square : OrificeShape::slot);
    p.length_m = from_double<T>(v.length_m);
    Material<T> m;
    m.density_kg_m3 = from_double<T>(v.density_kg_m3);
    m.porosity = from_double<T>(v.porosity);
    emit_result(emit, "beverloo_mass_rate", beverloo_mass_rate(p, m));
  }
  for (const DlaVector& v : kDlaVectors) {
    DlaParams<T> p;
    p.xi_m = from_double<T>(v.xi_m);
    p.Q_m2_s = from_double<T>(v.Q_m2_s);
    p.a_m = from_double<T>(v.a_m);
    p.alpha_rad = from_double<T>(v.alpha_rad);
    p.h_m = from_double<T>(v.h_m);
    const Result<DlaConfig<T>> c = dla_configure(p);
    emit("dla_configure status", c ? 0 : status_code(c.error()));
    if (!c) continue;
    const Result<DlaState<T>> s = dla_state(*c, from_double<T>(v.t_s));
    emit("dla_state status", s ? 0 : status_code(s.error()));
    if (s) {
      emit_fix(emit, "dla_state y", s->y_m);
      emit_fix(emit, "dla_state v", s->v_m_s);
      emit_fix(emit, "dla_state h1", s->h1_m);
    }
    emit_result(emit, "dla_empty_time", dla_empty_time(*c));
  }
  for (const DoseVector& v : kDoseVectors) {
    GravityProfile<T, 4> profile;
    for (int i = 0; i < v.n && i < 4; ++i) {
      (void)profile.push_back(from_double<T>(v.t_s[i]), from_double<T>(v.g_m_s2[i]));
    }
    const SqrtGravityRate<T> rate{from_double<T>(v.rate_ref_kg_s), from_double<T>(v.g_ref_m_s2)};
    emit_result(emit, "time_to_deliver",
                time_to_deliver(profile.view(), rate, from_double<T>(v.mass_kg),
                                from_double<T>(v.t_start_s)));
  }
}

template <class Emit>
void flow_table(Emit& emit) {
  using namespace dosekit::flight;
  // A measured-style table: rate ~ sqrt(g) with a plateau and a kink (slopes of both signs of
  // curvature), g from lunar to 2 g0.
  static constexpr double kG[] = {0.8, 1.62, 2.5, 3.71, 5.0, 9.81, 12.0, 19.6};
  static constexpr double kRate[] = {0.0021, 0.0030, 0.0037, 0.0045,
                                     0.0045, 0.0061, 0.0070, 0.0081};
  static FlowTable<Fix64> table;
  const Status s = table.configure(kG, kRate);
  emit("FlowTable configure status", status_code(s));
  if (s != Status::ok) return;
  for (int i = 0; i < 48; ++i) {
    const Sampled<Fix64> r = table.eval(Fix64::from_double(0.5 + 0.42 * i));
    emit("FlowTable eval status", status_code(r.status));
    emit_fix(emit, "FlowTable eval", r.value);
  }
}

template <class Emit>
void codecs(Emit& emit) {
  using namespace dosekit::flight;
  Lcg64 rng;
  std::array<std::uint8_t, 96> bytes{};
  for (std::uint8_t& b : bytes) b = static_cast<std::uint8_t>(rng.next() >> 56);
  for (const std::size_t n : {std::size_t{0}, std::size_t{1}, std::size_t{9}, std::size_t{96}}) {
    const std::span<const std::uint8_t> data(bytes.data(), n);
    emit("crc16_ccitt", crc16_ccitt(data, 0xFFFF));
    emit("crc16_ccitt_bitwise", crc16_ccitt_bitwise(data, 0xFFFF));
  }
  std::array<std::uint8_t, 128> packet{};
  SpacePacketHeader h;
  h.type = PacketType::tc;
  h.apid = 0x123;
  h.seq_count = 0x2ABC;
  const Result<std::size_t> n = encode_space_packet(h, std::span(bytes.data(), 40), packet);
  emit("encode_space_packet status", n ? 0 : status_code(n.error()));
  if (n) {
    const std::span<const std::uint8_t> wire(packet.data(), *n);
    emit("encode_space_packet size", static_cast<std::int64_t>(*n));
    std::int64_t header = 0;  // the six primary-header octets, big-endian
    for (std::size_t i = 0; i < kPrimaryHeaderSize; ++i) header = (header << 8) | packet[i];
    emit("encode_space_packet header octets", header);
    emit("encode_space_packet crc field", (packet[*n - 2] << 8) | packet[*n - 1]);
    const Result<DecodedPacket> d = decode_space_packet(wire);
    emit("decode_space_packet status", d ? 0 : status_code(d.error()));
    if (d) {
      emit("decode_space_packet apid", d->header.apid);
      emit("decode_space_packet seq_count", d->header.seq_count);
      emit("decode_space_packet payload size", static_cast<std::int64_t>(d->payload.size()));
    }
    packet[10] ^= 0x01;  // one flipped payload bit
    const Result<DecodedPacket> bad = decode_space_packet(wire);
    emit("decode_space_packet flipped status", bad ? 0 : status_code(bad.error()));
  }
  link::SensorFrame f;
  f.tick = 123456;
  f.t_ms = 7890;
  f.accel_m_s2 = 1.62f;
  f.load_kg = 0.0125f;
  f.flags = link::kLoadValid | link::kGateOpen;
  std::array<std::uint8_t, link::kSensorFrameSize> frame{};
  const Result<std::size_t> fn = link::encode(f, frame);
  emit("link encode SensorFrame status", fn ? 0 : status_code(fn.error()));
  emit("link encode SensorFrame crc of bytes", crc16_ccitt(frame, 0xFFFF));
  const Result<link::SensorFrame> back = link::decode_sensor_frame(frame);
  emit("link decode SensorFrame status", back ? 0 : status_code(back.error()));
  if (back) emit("link decode SensorFrame tick", back->tick);
}

// DoseEstimator<Fix64> over 8 s at 100 Hz: gate open at 0.5 s, a flow of 0.9 of the prior,
// stopped 3-4.5 s; load cell +-1 mg and accelerometer +-0.016 m/s^2 of uniform noise from the
// LCG (raw Fix64 steps, no floating point). Every 0.5 s: status, mass, flow, t_done, health.
template <class Emit>
void estimator(Emit& emit) {
  using namespace dosekit::flight;
  static DoseEstimator<Fix64> est;  // ~1 kB: static, not on a small target stack
  const auto prior =
      FlowPrior<Fix64>::sqrt_law(from_double<Fix64>(0.005), from_double<Fix64>(1.62));
  emit("DoseEstimator prior status", prior ? 0 : status_code(prior.error()));
  if (!prior) return;
  DoseConfig<Fix64> cfg;
  cfg.prior = *prior;
  cfg.target_mass_kg = from_double<Fix64>(1.0);  // not reached: t_done stays a prediction
  cfg.tick_s = from_double<Fix64>(0.01);
  emit("DoseEstimator configure status", status_code(est.configure(cfg)));
  Lcg64 rng;
  const Fix64 tick = from_double<Fix64>(0.01);
  const Fix64 per_tick = from_double<Fix64>(0.9 * 0.005 * 0.01);
  const Fix64 g = from_double<Fix64>(1.62);
  Fix64 m{};
  for (int k = 0; k < 800; ++k) {
    const bool open = k >= 50, stopped = k >= 300 && k < 450;
    if (open && !stopped) m += per_tick;
    DoseSample<Fix64> s;
    s.t_s = Fix64(k) * tick;
    s.mass_kg = m + Fix64::from_raw(static_cast<std::int64_t>(rng.next() >> 41) - (1LL << 22));
    s.accel_m_s2 = g + Fix64::from_raw(static_cast<std::int64_t>(rng.next() >> 37) - (1LL << 26));
    s.gate_open = open;
    const Status st = est.update(s);
    if (k % 50 == 49) {
      const DoseEstimate<Fix64>& e = est.estimate();
      emit("DoseEstimator update status", status_code(st));
      emit_fix(emit, "DoseEstimator mass", e.mass_kg);
      emit_fix(emit, "DoseEstimator flow", e.flow_kg_s);
      emit_fix(emit, "DoseEstimator t_done", e.t_done_s);
      emit("DoseEstimator health", static_cast<std::int64_t>(e.health));
    }
  }
  emit("DoseEstimator jam_count", est.estimate().jam_count);
}

}  // namespace golden_detail

/// Calls emit(const char* label, std::int64_t value) for every golden value, in order.
template <class Emit>
void eval_golden(Emit&& emit) {
  golden_detail::arithmetic(emit);
  golden_detail::models(emit);
  golden_detail::flow_table(emit);
  golden_detail::estimator(emit);
  golden_detail::codecs(emit);
}

}  // namespace dosekit::vectors
