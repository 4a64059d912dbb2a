// The dosing station as the bench simulates it: a hopper whose mass flow follows a ground
// table at the instantaneous g along its axis, a gate, a piezo vibrator and a seeded jam
// process (arching), likelier at low g and cleared by high g or vibration, as the seed
// paper's Fig. 11 and ESA's 2011 dosing-station parabolic flight saw.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "dosekit/hil/ground_table.hpp"
#include "dosekit/hil/rng.hpp"

namespace dosekit::hil {

struct PlantConfig {
  double hopper_mass_kg = 0.2;  ///< initial fill (kg)
  /// Jam hazard while grains flow (1/s): jam_rate_max * max(0, 1 - g/g_jam)^2, g in g0.
  double jam_rate_max_per_s = 0.15;
  double jam_g_limit_g0 = 0.5;  ///< g_jam: above it no arch forms (g0)
  /// Clearing by gravity (1/s): clear_rate_g * max(0, g/g0 - clear_g_threshold).
  double clear_rate_g_per_s = 3.0;
  double clear_g_threshold_g0 = 1.0;
  /// Clearing by the vibrator while on (1/s): clear_rate_vib * g/g0 (the grains still need
  /// a body force to leave once the arch is broken).
  double clear_rate_vib_per_s = 2.0;
  double flow_scale = 1.0;  ///< multiplies the rate (plant-vs-flight-prior mismatch studies)
  /// A model flow law rate(g) (kg/s) used instead of the table when set (--plant-flow).
  std::function<double(double)> flow_law;
};

/// The plant's true rate at g (kg/s): flow_scale x (flow_law or table).
double plant_rate_kg_s(const PlantConfig& config, const GroundTable& table, double g_m_s2);

/// Beverloo (flightlib beverloo_mass_rate, 3D circular) for the station of the shipped table:
/// D = 4 mm, d = 0.3 mm, C = 0.58, k = 1.5, sandstone; 0 for g <= 0.
double beverloo_station_rate_kg_s(double g_m_s2);

/// One jam of the plant: when it formed, when and how it cleared.
struct JamEvent {
  double t_start_s = 0.0;
  double t_end_s = -1.0;      ///< -1: still jammed at the end of the run
  std::string cleared_by;     ///< "gravity", "vibration" or "" (not cleared)
  double g_start_m_s2 = 0.0;  ///< axial g when it formed
};

class Plant {
 public:
  Plant(GroundTable table, PlantConfig config, std::uint64_t seed);

  /// Advances by dt at axial gravity g with the given actuator state.
  void step(double t_s, double dt_s, double g_axial_m_s2, bool gate_open, bool vibrator_on);

  [[nodiscard]] double delivered_kg() const { return m_delivered_kg; }
  [[nodiscard]] double hopper_kg() const { return m_hopper_kg; }
  [[nodiscard]] double flow_kg_s() const { return m_flow_kg_s; }  ///< rate of the last step
  [[nodiscard]] bool jammed() const { return m_jammed; }
  [[nodiscard]] bool empty() const { return m_hopper_kg <= 0.0; }
  [[nodiscard]] const std::vector<JamEvent>& jams() const { return m_jams; }
  [[nodiscard]] const GroundTable& table() const { return m_table; }
  [[nodiscard]] const PlantConfig& config() const { return m_cfg; }

  /// Jam hazard and clearing rates at g (1/s); public so tests and docs can show them.
  [[nodiscard]] double jam_rate_per_s(double g_m_s2) const;
  [[nodiscard]] double clear_rate_gravity_per_s(double g_m_s2) const;
  [[nodiscard]] double clear_rate_vibration_per_s(double g_m_s2) const;

 private:
  GroundTable m_table;
  PlantConfig m_cfg;
  Rng m_rng;
  double m_hopper_kg;
  double m_delivered_kg = 0.0;
  double m_flow_kg_s = 0.0;
  bool m_jammed = false;
  std::vector<JamEvent> m_jams;
};

}  // namespace dosekit::hil
