// Hopper geometry: the converging-section volume, and the porosity of a bed that never reaches
// the straight section (small fills of fig8), measured in the converging stages it fills.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "dosekit/dem/case/run.hpp"
#include "dosekit/dem/case/scenario/hopper.hpp"

namespace dem = dosekit::dem;

namespace {

double frustum(double h, double s0, double s1) {  // square frustum of sides s0, s1
  return h / 3.0 * (s0 * s0 + s1 * s1 + s0 * s1);
}

// Centres of a cubic lattice (spacing s) inside the hopper up to z_top: one grain of
// diameter s per cell, so the solid fraction is pi/6 up to the staircase at the walls.
std::vector<dem::Grain> lattice_bed(const dem::Scenario& sc, double s, double z_top) {
  std::vector<dem::Grain> bed;
  for (double z = 0.5 * s; z < z_top; z += s) {
    double side = 0.0;
    for (std::size_t k = 0; k + 1 < sc.converging.size(); ++k) {
      const auto& p = sc.converging[k];
      const auto& q = sc.converging[k + 1];
      if (z >= p.z && z <= q.z) side = p.side_x + (z - p.z) / (q.z - p.z) * (q.side_x - p.side_x);
    }
    const int n = static_cast<int>(std::floor(side / s));
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) {
        bed.push_back({-0.5 * n * s + (i + 0.5) * s, -0.5 * n * s + (j + 0.5) * s, z, s});
      }
    }
  }
  return bed;
}

}  // namespace

TEST(HopperGeometry, Fig8ConvergingVolumeIsTwoFrustums) {
  const dem::CaseConfig c = dem::default_case("fig8");
  const dem::Scenario sc = dem::build_scenario(c, 1.3e-3);
  const double hs = c.stage_height_m;
  EXPECT_NEAR(dem::hopper_volume(sc, 0.0, hs), frustum(hs, c.orifice_m, c.stage1_out_m), 1e-15);
  EXPECT_NEAR(dem::hopper_volume(sc, hs, 2 * hs), frustum(hs, c.stage1_out_m, c.width_m), 1e-15);
  // Straight box above: width^2 per metre; a slab across the junction adds both parts.
  EXPECT_NEAR(dem::hopper_volume(sc, 2 * hs, 2 * hs + 0.01), c.width_m * c.width_m * 0.01, 1e-15);
  EXPECT_NEAR(dem::hopper_volume(sc, 0.5 * hs, 2 * hs + 0.01),
              dem::hopper_volume(sc, 0.5 * hs, hs) + dem::hopper_volume(sc, hs, 2 * hs) +
                  c.width_m * c.width_m * 0.01,
              1e-15);
}

TEST(HopperGeometry, SlotWedgeVolumeIsATrapezoidPrism) {
  dem::CaseConfig c = dem::default_case("slot");
  const dem::Scenario sc = dem::build_scenario(c, 1.3e-3);
  const double zw = sc.straight_z0;
  ASSERT_GT(zw, 0.0);
  EXPECT_NEAR(dem::hopper_volume(sc, 0.0, zw),
              0.5 * (c.orifice_m + c.width_m) * zw * c.slot_thickness_m, 1e-15);
}

TEST(HopperGeometry, BedInTheConvergingPartHasItsRealPorosity) {
  const dem::CaseConfig c = dem::default_case("fig8");
  const dem::Scenario sc = dem::build_scenario(c, 1.3e-3);
  const double s = 0.2e-3;
  // Stays below the straight section (z < 2 hs = 8 mm), as a 1500-grain fig8 fill does.
  const auto bed = lattice_bed(sc, s, 6.5e-3);
  const double phi = dem::bed_porosity(sc, bed, s);
  // A cubic packing has porosity 1 - pi/6 = 0.4764; the lattice's staircase at the slanted
  // walls leaves a few per cent of each layer empty.
  EXPECT_GT(phi, 1.0 - std::numbers::pi / 6.0 - 0.005);
  EXPECT_LT(phi, 1.0 - std::numbers::pi / 6.0 + 0.04);
}

TEST(HopperGeometry, HeapedBedIsMeasuredBelowItsSlopingSurface) {
  // A small fill lies heaped on the sloped stage walls, its surface far from level. Measuring
  // up to the top grain would count the air above the flanks (porosity ~0.66 for a settled
  // 1200-grain fig8 bed, against ~0.43 in its core); the filled core must read as packed.
  const dem::CaseConfig c = dem::default_case("fig8");
  const dem::Scenario sc = dem::build_scenario(c, 1.3e-3);
  const double s = 0.2e-3;
  std::vector<dem::Grain> heap;
  for (const auto& g : lattice_bed(sc, s, 7.5e-3)) {
    if (g.z < 2.5e-3 + 0.4 * std::max(std::abs(g.x), std::abs(g.y))) heap.push_back(g);
  }
  const double phi = dem::bed_porosity(sc, heap, s);
  EXPECT_GT(phi, 1.0 - std::numbers::pi / 6.0 - 0.005);
  EXPECT_LT(phi, 1.0 - std::numbers::pi / 6.0 + 0.04);
  // Too thin to have a core (a single layer of grains): not measured.
  const std::vector<dem::Grain> layer = {{0, 0, 0.5e-3, 1e-3}, {1e-3, 0, 0.5e-3, 1e-3}};
  EXPECT_EQ(dem::bed_porosity(sc, layer, 1e-3), 1.0);
}

TEST(HopperGeometry, StraightSectionIsMeasuredInItsCoreAwayFromTheLooseWallLayer) {
  // A silo bed: a cubic lattice (porosity 1 - pi/6) in its core, and a looser ring of grains
  // within 2 d of the side walls. The core measurement reads the lattice's porosity only.
  const dem::CaseConfig c = dem::default_case("silo");  // 20 mm box
  const dem::Scenario sc = dem::build_scenario(c, 1.3e-3);
  const double s = 1e-3, hw = 0.5 * c.width_m;
  std::vector<dem::Grain> bed;
  for (double z = 0.5 * s; z < 12e-3; z += s) {
    for (double x = -hw + 0.5 * s; x < hw; x += s) {
      for (double y = -hw + 0.5 * s; y < hw; y += s) {
        const bool ring = std::max(std::abs(x), std::abs(y)) > hw - 2.0 * s;
        const long k = std::lround((x + y + z) / s);
        if (!ring || k % 2 == 0) bed.push_back({x, y, z, s});  // half the ring's sites empty
      }
    }
  }
  EXPECT_NEAR(dem::bed_porosity(sc, bed, s), 1.0 - std::numbers::pi / 6.0, 1e-9);
}
