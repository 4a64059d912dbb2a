// Dosing-station plant: table-driven flow, gate, vibrator, jam process, emptying hopper.
#include "dosekit/hil/plant.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "dosekit/flight/beverloo.hpp"
#include "dosekit/hil/profile.hpp"

namespace dosekit::hil {

double plant_rate_kg_s(const PlantConfig& config, const GroundTable& table, double g) {
  return config.flow_scale * (config.flow_law ? config.flow_law(g) : table.mass_rate_kg_s(g));
}

double beverloo_station_rate_kg_s(double g) {
  if (!(g > 0.0)) return 0.0;
  // The plant is physics at any g: flightlib's Beverloo accepts g only inside its envelope
  // (domain.hpp), and W is exactly proportional to sqrt(g), so scale from the nearest edge.
  namespace dm = dosekit::flight::domain;
  const double g_eval = std::clamp(g, dm::kGMin, dm::kGMax);
  dosekit::flight::BeverlooParams<double> p;
  p.g_m_s2 = g_eval;
  p.D_m = 0.004;
  p.d_m = 0.0003;
  const auto w = dosekit::flight::beverloo_mass_rate(p, dosekit::flight::Material<double>{});
  return w ? *w * std::sqrt(g / g_eval) : 0.0;
}

Plant::Plant(GroundTable table, PlantConfig config, std::uint64_t seed)
    : m_table(std::move(table)), m_cfg(config), m_rng(seed, 1), m_hopper_kg(config.hopper_mass_kg) {
  const auto bad = [](double v) { return !std::isfinite(v) || v < 0.0; };
  if (bad(m_cfg.hopper_mass_kg) || bad(m_cfg.jam_rate_max_per_s) || bad(m_cfg.clear_rate_g_per_s) ||
      bad(m_cfg.clear_rate_vib_per_s) || bad(m_cfg.clear_g_threshold_g0) || bad(m_cfg.flow_scale) ||
      !(m_cfg.jam_g_limit_g0 > 0.0)) {
    throw std::invalid_argument("plant: configuration values must be finite and >= 0");
  }
}

double Plant::jam_rate_per_s(double g) const {
  const double x = std::max(0.0, 1.0 - (g / kG0) / m_cfg.jam_g_limit_g0);
  return m_cfg.jam_rate_max_per_s * x * x;
}

double Plant::clear_rate_gravity_per_s(double g) const {
  return m_cfg.clear_rate_g_per_s * std::max(0.0, g / kG0 - m_cfg.clear_g_threshold_g0);
}

double Plant::clear_rate_vibration_per_s(double g) const {
  return m_cfg.clear_rate_vib_per_s * std::max(0.0, g / kG0);
}

void Plant::step(double t_s, double dt_s, double g, bool gate_open, bool vibrator_on) {
  m_flow_kg_s = 0.0;
  if (m_jammed) {
    // Competing clearing processes: one draw for "cleared this step", one for the cause.
    const double rg = clear_rate_gravity_per_s(g);
    const double rv = vibrator_on ? clear_rate_vibration_per_s(g) : 0.0;
    const double total = rg + rv;
    if (total > 0.0 && m_rng.bernoulli(1.0 - std::exp(-total * dt_s))) {
      m_jammed = false;
      m_jams.back().t_end_s = t_s;
      m_jams.back().cleared_by = m_rng.uniform() * total < rg ? "gravity" : "vibration";
    } else {
      return;
    }
  }
  if (!gate_open || m_hopper_kg <= 0.0) return;
  const double rate = plant_rate_kg_s(m_cfg, m_table, g);
  if (rate <= 0.0) return;
  if (m_rng.bernoulli(1.0 - std::exp(-jam_rate_per_s(g) * dt_s))) {
    m_jammed = true;
    m_jams.push_back({t_s, -1.0, "", g});
    return;
  }
  const double dm = std::min(m_hopper_kg, rate * dt_s);
  m_hopper_kg -= dm;
  m_delivered_kg += dm;
  m_flow_kg_s = dm / dt_s;
}

}  // namespace dosekit::hil
