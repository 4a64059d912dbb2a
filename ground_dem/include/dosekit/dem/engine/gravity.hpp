// Gravity: a constant vector or a time profile g(t), linearly interpolated, held constant
// outside the tabulated range.
#pragma once

#include <string>
#include <vector>

#include "dosekit/dem/engine/vec3.hpp"

namespace dosekit::dem {

class GravityProfile {
 public:
  GravityProfile() = default;
  static GravityProfile constant(Vec3 g);
  /// A profile in flightlib's CSV form (profile_csv.hpp: `t_s,g_m_s2[,gx_m_s2,gy_m_s2]`, g
  /// along the hopper axis, i.e. -z here; also `t_s,g` and `t_s,gx,gy,gz`). Throws
  /// std::runtime_error naming the file, the line and the column.
  static GravityProfile from_csv(const std::string& path);

  [[nodiscard]] Vec3 at(double t_s) const;
  [[nodiscard]] double max_magnitude() const;
  [[nodiscard]] const std::vector<double>& times() const { return m_t; }
  [[nodiscard]] const std::vector<Vec3>& values() const { return m_g; }
  static GravityProfile from_table(std::vector<double> t, std::vector<Vec3> g);

 private:
  std::vector<double> m_t;
  std::vector<Vec3> m_g;
};

}  // namespace dosekit::dem
