// The three hopper scenarios (fig8, slot, silo): walls, gate, periodic axis, where grains are
// inserted, where they leave, and the straight section where the bed porosity is measured.
// z = 0 is the outlet plane (the gate) in every scenario.
#pragma once

#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "dosekit/dem/case/case_config.hpp"
#include "dosekit/dem/engine/neighbor_list.hpp"
#include "dosekit/dem/engine/walls.hpp"

namespace dosekit::dem {

struct Scenario {
  std::vector<Wall> walls;
  std::size_t gate = std::numeric_limits<std::size_t>::max();  ///< wall index of the gate
  bool gate_is_hole = false;  ///< silo: the gate is the floor's hole being shut
  Periodic periodic;
  Bounds bounds;  ///< cell-grid box; grains leaving it are removed
  double fill_x0 = 0, fill_x1 = 0, fill_y0 = 0, fill_y1 = 0;  ///< insertion footprint
  double fill_z0 = 0;   ///< lowest insertion height (grains stack upwards)
  double z_remove = 0;  ///< grains whose centre falls below this have left
  double outlet_x0 = 0, outlet_x1 = 0, outlet_y0 = 0, outlet_y1 = 0;  ///< outlet footprint
  bool outlet_all_y = false;        ///< slot: the outlet spans the whole periodic length
  double straight_z0 = 0;           ///< bottom of the straight (prismatic) section
  double straight_area_m2 = 0;      ///< its cross-section
  bool straight_has_floor = false;  ///< silo: a wall at straight_z0 (wall layer excluded)
  /// Inner cross-section below the straight section: (z, side along x, side along y) points
  /// from the outlet plane up to straight_z0, each side linear in z between points (fig8:
  /// two square frustums, slot: the wedge). Empty when the straight section starts at z = 0.
  struct SectionPoint {
    double z, side_x, side_y;
  };
  std::vector<SectionPoint> converging;
};

/// Inner volume of the hopper between heights a < b (m^3): the converging part from
/// `converging` (exact: each piece's area is quadratic in z), the straight part above.
double hopper_volume(const Scenario& sc, double a, double b);

/// Builds the geometry of `cfg.scenario` for grains up to `d_max_m`.
Scenario build_scenario(const CaseConfig& cfg, double d_max_m);

/// Diameters of a normal distribution (mean d, sd rel*d) truncated to [d_min, d_max] with
/// d_max/d_min = ratio and the mean in the middle (Box-Muller on a seeded mt19937_64).
class SizeSampler {
 public:
  SizeSampler(double mean_m, double sd_rel, double ratio, std::uint64_t seed);
  double next();
  [[nodiscard]] double d_min() const { return m_min; }
  [[nodiscard]] double d_max() const { return m_max; }
  std::mt19937_64& rng() { return m_rng; }
  double uniform();  ///< in [0, 1)

 private:
  double m_mean, m_sd, m_min, m_max;
  std::mt19937_64 m_rng;
};

struct Grain {
  double x, y, z, d;
};
/// Non-overlapping insertion on a jittered lattice over the fill footprint, layer by layer
/// from fill_z0 upwards (spacing 1.1 d_max; jitter keeps every pair and wall clear).
std::vector<Grain> insert_grains(const Scenario& sc, std::size_t count, SizeSampler& sizes);

/// Solid fraction complement of the settled bed, exact sphere-slab volumes. Measured in the
/// straight section's core (slab from its bottom, +2 d if a floor, to 2 d below the highest
/// grain centre, and 2 d in from the side walls: the bulk, not the looser layer at a wall)
/// when the bed reaches at least one diameter into it; a bed that stays in the
/// converging part (small fills of fig8 and slot) is measured over its filled core below the
/// sloping surface instead (slices d/2 thick at >= 90 % of the densest slice's solid
/// fraction, see hopper.cpp). Returns porosity; 1 when the bed is too thin to measure.
double bed_porosity(const Scenario& sc, const std::vector<Grain>& bed, double d_mean_m);

}  // namespace dosekit::dem
