// Bench sensors: value = quantise(truth + bias + noise), invalid with probability dropout_p.
#include "dosekit/hil/sensors.hpp"

#include <cmath>
#include <stdexcept>

namespace dosekit::hil {

Sensors::Sensors(SensorConfig config, std::uint64_t seed)
    : m_cfg(config), m_rng(seed, 2), m_spike_rng(seed, 3) {
  const auto bad = [](double v) { return !std::isfinite(v) || v < 0.0; };
  if (!(m_cfg.rate_hz > 0.0) || !std::isfinite(m_cfg.rate_hz) || bad(m_cfg.accel_noise_m_s2) ||
      bad(m_cfg.accel_quant_m_s2) || bad(m_cfg.load_noise_kg) || bad(m_cfg.load_quant_kg) ||
      !std::isfinite(m_cfg.accel_bias_m_s2) || !std::isfinite(m_cfg.load_bias_kg) ||
      !(m_cfg.dropout_p >= 0.0 && m_cfg.dropout_p <= 1.0) ||
      !(m_cfg.load_noise_vib_factor >= 1.0) || !(m_cfg.spike_p >= 0.0 && m_cfg.spike_p <= 1.0) ||
      !std::isfinite(m_cfg.accel_spike_m_s2) || !std::isfinite(m_cfg.load_spike_kg)) {
    throw std::invalid_argument("sensors: rate must be > 0, noise and LSB >= 0, dropout in [0,1]");
  }
}

double Sensors::quantise(double v, double lsb) {
  return lsb > 0.0 ? lsb * std::round(v / lsb) : v;
}

SensorSample Sensors::sample(double g_axial_m_s2, double delivered_kg, bool vibrating) {
  SensorSample s;
  // Every draw happens whatever the dropout outcome, so the noise sequence of a seed does not
  // depend on the dropout probability.
  const double na = m_rng.normal();
  const double nl = m_rng.normal();
  const bool drop_a = m_rng.bernoulli(m_cfg.dropout_p);
  const bool drop_l = m_rng.bernoulli(m_cfg.dropout_p);
  // Spikes draw from their own stream: enabling them leaves the noise and dropouts alone.
  const bool spike_a = m_spike_rng.bernoulli(m_cfg.spike_p);
  const bool spike_l = m_spike_rng.bernoulli(m_cfg.spike_p);
  const double sign_a = m_spike_rng.bernoulli(0.5) ? 1.0 : -1.0;
  const double sign_l = m_spike_rng.bernoulli(0.5) ? 1.0 : -1.0;
  s.accel_valid = !drop_a;
  s.load_valid = !drop_l;
  s.accel_m_s2 = drop_a
                     ? 0.0
                     : quantise(g_axial_m_s2 + m_cfg.accel_bias_m_s2 + m_cfg.accel_noise_m_s2 * na +
                                    (spike_a ? sign_a * m_cfg.accel_spike_m_s2 : 0.0),
                                m_cfg.accel_quant_m_s2);
  s.load_kg = drop_l ? 0.0
                     : quantise(delivered_kg + m_cfg.load_bias_kg +
                                    m_cfg.load_noise_kg *
                                        (vibrating ? m_cfg.load_noise_vib_factor : 1.0) * nl +
                                    (spike_l ? sign_l * m_cfg.load_spike_kg : 0.0),
                                m_cfg.load_quant_kg);
  return s;
}

}  // namespace dosekit::hil
