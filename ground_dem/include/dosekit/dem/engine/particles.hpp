// Grains in structure-of-arrays form (one std::vector per component, hot loops stream them).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace dosekit::dem {

/// A grain's contact with one wall, kept per grain in a few fixed slots.
struct WallSlot {
  std::int32_t wall = -1;  ///< wall index, -1 = free
  /// The 4 bytes the alignment of xi leaves, named so that they hold 0: checkpoints and saved
  /// states write the slots raw, and padding made two identical runs' files differ there.
  std::int32_t unused = 0;
  double xi[3] = {0.0, 0.0, 0.0};
  double m_roll[3] = {0.0, 0.0, 0.0};
};
static_assert(sizeof(WallSlot) == 2 * sizeof(std::int32_t) + 6 * sizeof(double), "no padding");
inline constexpr std::size_t kWallSlots = 4;  ///< walls one grain can touch at once

struct Particles {
  std::vector<double> x, y, z;       ///< position (m)
  std::vector<double> vx, vy, vz;    ///< velocity (m/s)
  std::vector<double> wx, wy, wz;    ///< angular velocity (rad/s)
  std::vector<double> fx, fy, fz;    ///< force (N)
  std::vector<double> tx, ty, tz;    ///< torque (N m)
  std::vector<double> r;             ///< radius (m)
  std::vector<double> m;             ///< mass (kg)
  std::vector<double> inv_m;         ///< 1/m (1/kg); 0 = frozen (a fixed grain of a rough base)
  std::vector<double> inv_i;         ///< 1/I, I = 2/5 m r^2 (0 = rotation locked)
  std::vector<std::uint32_t> id;     ///< insertion order, stable across re-sorting, never reused
  std::vector<std::uint8_t> active;  ///< 0 once the grain has left (compacted at the next rebuild)
  std::vector<WallSlot> walls;       ///< kWallSlots per grain
  /// Velocities predicted at the force time, v(n+1/2) + dt/2 a(n), so that the dashpots see a
  /// second-order velocity (not a half-step-old one). Scratch, refilled each step; one record
  /// per grain, as the pair pass reads all six of a partner's at once (one or two cache lines,
  /// not six).
  struct Predicted {
    double vx, vy, vz, wx, wy, wz;
  };
  std::vector<Predicted> pv;
  /// The id the next added grain gets: one past the largest ever given (grains dropped at a
  /// rebuild do not free theirs).
  std::uint32_t next_id = 0;

  [[nodiscard]] std::size_t size() const { return x.size(); }
  /// Appends a grain at rest.
  void add(double px, double py, double pz, double radius, double density);
  /// Freezes grain i in place (LAMMPS `fix freeze`): at rest, never integrated, infinitely
  /// heavy in its contacts; pairs of two frozen grains are not listed.
  void freeze(std::size_t i);
  /// Keeps the grains `order[k]` (old indices) in that order; drops the others.
  void reorder(const std::vector<std::uint32_t>& order, int threads = 1);
  /// reorder's buffers, kept between calls for their capacity (not state: never saved).
  std::vector<double> scratch_;
  std::vector<std::uint32_t> scratch_id_;
  std::vector<std::uint8_t> scratch_active_;
  std::vector<WallSlot> scratch_walls_;
};

}  // namespace dosekit::dem
