// Gravity profiles for the bench: g(t) along the hopper axis plus optional lateral
// components, from CSV (flightlib's one form, profile_csv.hpp) or built-in scenarios (parabolic
// flights, Mars and Moon surface, the paper's Fig. 11). Linear interpolation between points; held
// at the ends.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "dosekit/flight/profile_csv.hpp"
#include "dosekit/flight/units.hpp"

namespace dosekit::hil {

using flight::kG0;  ///< standard gravity (m/s^2), flightlib/units.hpp

/// Bad profile input; what() names the file and line (or the profile name).
class ProfileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// t_s, g along the hopper axis (positive towards the outlet), lateral gx, gy: flightlib's
/// point type, which its CSV reader (profile_csv.hpp) fills.
using flight::GravityPoint;

class GravityProfile {
 public:
  /// Points must be at least two, finite, strictly increasing in time (ProfileError).
  GravityProfile(std::string name, std::vector<GravityPoint> points);

  /// Reads `t_s,g_m_s2` with optional `gx,gy` columns; a header line is required.
  static GravityProfile from_csv(const std::string& path);
  /// Parses CSV text (`origin` names it in messages).
  static GravityProfile from_csv_text(const std::string& text, const std::string& origin);
  /// One of builtin_names(); ProfileError otherwise.
  static GravityProfile builtin(const std::string& name);
  static const std::vector<std::string>& builtin_names();

  /// Linearly interpolated at t (held constant outside the profile's time span).
  [[nodiscard]] GravityPoint at(double t_s) const;
  [[nodiscard]] double start_s() const { return m_points.front().t_s; }
  [[nodiscard]] double end_s() const { return m_points.back().t_s; }
  [[nodiscard]] double duration_s() const { return end_s() - start_s(); }
  [[nodiscard]] const std::string& name() const { return m_name; }
  [[nodiscard]] const std::vector<GravityPoint>& points() const { return m_points; }

 private:
  std::string m_name;
  std::vector<GravityPoint> m_points;
  mutable std::size_t m_hint = 0;  // last segment used: replay queries t in increasing order
};

/// Per-built-in scenario defaults: when the default dose should be complete, and what the
/// profile is for. CSV profiles get target = 60 % of their duration.
struct ScenarioDefaults {
  double dose_target_time_s = 0.0;  ///< the default dose is what the plant delivers by then
  std::string description;
  bool vibrator = true;  ///< fig11 replays the paper's experiment: no vibrator
};
ScenarioDefaults scenario_defaults(const GravityProfile& profile);

}  // namespace dosekit::hil
