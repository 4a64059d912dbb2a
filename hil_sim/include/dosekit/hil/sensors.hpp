// Bench sensors: an accelerometer along the hopper axis and a load cell under the receiving
// cup (reporting delivered mass; assumed g-compensated by the station electronics). Noise,
// bias, quantisation, sample rate, dropouts and spikes are configurable and seeded.
#pragma once

#include <cstdint>

#include "dosekit/hil/rng.hpp"

namespace dosekit::hil {

struct SensorConfig {
  double rate_hz = 50.0;               ///< sample (= control) rate (Hz)
  double accel_noise_m_s2 = 0.02;      ///< 1-sigma white noise (m/s^2)
  double accel_bias_m_s2 = 0.01;       ///< constant bias (m/s^2)
  double accel_quant_m_s2 = 0.005;     ///< LSB (m/s^2); 0 = none
  double load_noise_kg = 2e-4;         ///< 1-sigma white noise (kg)
  double load_bias_kg = 0.0;           ///< constant bias (kg)
  double load_quant_kg = 1e-4;         ///< LSB (kg); 0 = none
  double load_noise_vib_factor = 3.0;  ///< load-cell noise x this while the vibrator runs
  double dropout_p = 0.0;              ///< probability that a sample of a sensor is invalid
  double spike_p = 0.0;                ///< probability that a valid sample carries a spike
  double accel_spike_m_s2 = 5.0;       ///< spike size (random sign) (m/s^2)
  double load_spike_kg = 0.01;         ///< spike size (random sign) (kg)
};

struct SensorSample {
  double accel_m_s2 = 0.0;
  bool accel_valid = false;
  double load_kg = 0.0;
  bool load_valid = false;
};

class Sensors {
 public:
  /// Throws std::invalid_argument for a non-positive rate, negative noise/LSB or p outside [0,1].
  Sensors(SensorConfig config, std::uint64_t seed);
  [[nodiscard]] SensorSample sample(double g_axial_m_s2, double delivered_kg, bool vibrating);
  [[nodiscard]] const SensorConfig& config() const { return m_cfg; }

 private:
  static double quantise(double v, double lsb);
  SensorConfig m_cfg;
  Rng m_rng;
  Rng m_spike_rng;
};

}  // namespace dosekit::hil
