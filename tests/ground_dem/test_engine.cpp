// Engine pieces against independent computations: neighbour list vs brute force, wall
// geometry, gravity profiles, the steady-rate fit vs GSL, case files.
#include <gsl/gsl_fit.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "dosekit/dem/case/run.hpp"
#include "dosekit/dem/case/steady_fit.hpp"
#include "dosekit/dem/engine/gravity.hpp"
#include "dosekit/dem/engine/neighbor_list.hpp"
#include "dosekit/dem/engine/walls.hpp"

namespace dem = dosekit::dem;

namespace {

std::string temp_file(const std::string& name, const std::string& text) {
  const std::string path = std::string(DOSEKIT_BINARY_DIR) + "/dem_test_" + name;
  std::ofstream(path) << text;
  return path;
}

std::set<std::pair<std::uint32_t, std::uint32_t>> list_pairs(const dem::Particles& p,
                                                             const dem::NeighborList& nl) {
  std::set<std::pair<std::uint32_t, std::uint32_t>> out;
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (std::uint32_t k = nl.start[i]; k < nl.start[i + 1]; ++k) {
      const std::uint32_t a = p.id[i], b = p.id[nl.partner[k]];
      out.insert({std::min(a, b), std::max(a, b)});
    }
  }
  return out;
}

}  // namespace

TEST(NeighborList, HalfListEqualsBruteForcePairsWithinCutoffIncludingPeriodicImages) {
  // Open box, periodic along y (slot hopper), along x and y (chute); a tenth of the grains
  // frozen (pairs of two frozen grains are never listed). In a cube (cells in z-major order:
  // z, y, x from slowest to fastest), a box 3x as long in x (x, y, z) and one 3x as long in y
  // (y, x, z): so a periodic axis wraps as the fastest, the middle and the slowest.
  for (int shape = 0; shape < 3; ++shape) {
    for (int mode = 0; mode < 3; ++mode) {
      SCOPED_TRACE("shape " + std::to_string(shape) + " (cube, long x, long y), periodic mode " +
                   std::to_string(mode) + " (none, y, x+y)");
      const bool px = mode == 2, py = mode >= 1;
      dem::Particles p;
      std::mt19937_64 rng(7);
      std::uniform_real_distribution<double> u(0.0, 1.0);
      const double L = 0.01, skin = 2e-4;
      const double Lx = shape == 1 ? 3 * L : L, Ly = shape == 2 ? 3 * L : L;
      for (int k = 0; k < (shape == 0 ? 600 : 1800); ++k) {
        p.add(Lx * u(rng), Ly * u(rng), L * u(rng), 2e-4 + 3e-4 * u(rng), 2900.0);
        if (k % 10 == 0) p.freeze(p.size() - 1);
      }
      dem::Periodic per;
      per.x = dem::PeriodicAxis{px, 0.0, Lx};
      per.y = dem::PeriodicAxis{py, 0.0, Ly};
      dem::NeighborList nl;
      nl.build(p, {}, skin, per, dem::Bounds{{0, 0, 0}, {Lx, Ly, L}}, 2);
      // The order is the one meant: the grains' cells along the slowest axis ascend (a periodic
      // long axis counts half: 1.5 L against L, still the longest).
      const int slow = shape == 0 ? 2 : shape == 1 ? 0 : 1;
      const double span[3] = {Lx, Ly, L};
      double r_max = 0.0;
      for (const double r : p.r) r_max = std::max(r_max, r);
      const int cells = static_cast<int>(std::floor(span[slow] / (2.0 * r_max + skin)));
      auto cell_of = [&](std::size_t i) {
        const double c[3] = {p.x[i], p.y[i], p.z[i]};
        return std::min(cells - 1, static_cast<int>(std::floor(c[slow] / span[slow] * cells)));
      };
      for (std::size_t i = 1; i < p.size(); ++i)
        ASSERT_LE(cell_of(i - 1), cell_of(i)) << "grain " << i;
      std::set<std::pair<std::uint32_t, std::uint32_t>> brute;
      std::size_t frozen_pairs_in_reach = 0;
      for (std::size_t i = 0; i < p.size(); ++i) {
        for (std::size_t j = i + 1; j < p.size(); ++j) {
          double dx = p.x[i] - p.x[j], dy = p.y[i] - p.y[j];
          if (px) dx -= Lx * std::nearbyint(dx / Lx);
          if (py) dy -= Ly * std::nearbyint(dy / Ly);
          const double dz = p.z[i] - p.z[j];
          const double rc = p.r[i] + p.r[j] + skin;
          if (dx * dx + dy * dy + dz * dz < rc * rc) {
            if (p.inv_m[i] == 0.0 && p.inv_m[j] == 0.0) {
              ++frozen_pairs_in_reach;
              continue;
            }
            brute.insert({std::min(p.id[i], p.id[j]), std::max(p.id[i], p.id[j])});
          }
        }
      }
      const int periodic = mode;
      EXPECT_GT(frozen_pairs_in_reach, 0U) << "mode " << mode;  // the exclusion is exercised
      // m* of each pair: a frozen grain is infinitely heavy.
      for (std::size_t i = 0; i < p.size(); ++i) {
        for (std::uint32_t k = nl.start[i]; k < nl.start[i + 1]; ++k) {
          const std::size_t j = nl.partner[k];
          const double want = p.inv_m[i] == 0.0   ? p.m[j]
                              : p.inv_m[j] == 0.0 ? p.m[i]
                                                  : p.m[i] * p.m[j] / (p.m[i] + p.m[j]);
          ASSERT_EQ(nl.m_eff[k], want);
        }
      }
      EXPECT_EQ(list_pairs(p, nl), brute)
          << "periodic mode " << periodic << " (0 none, 1 y, 2 x+y)";
      EXPECT_GT(brute.size(), 100U);
      // Reverse CSR lists exactly the pairs where a grain is second.
      std::size_t reverse = 0;
      for (std::size_t j = 0; j < p.size(); ++j) {
        for (std::uint32_t k = nl.rstart[j]; k < nl.rstart[j + 1]; ++k) {
          EXPECT_EQ(nl.partner[nl.rpair[k]], j);
          ++reverse;
        }
      }
      EXPECT_EQ(reverse, nl.pairs());
    }
  }
}

TEST(NeighborList, ContactHistorySurvivesARebuildThatReordersGrains) {
  dem::Particles p;
  p.add(0.0010, 0.001, 0.001, 5e-4, 2900.0);  // id 0, cell 0
  p.add(0.0019, 0.001, 0.001, 5e-4, 2900.0);  // id 1, cell 1 (cut-off 1.1 mm)
  p.add(0.0080, 0.001, 0.001, 5e-4, 2900.0);  // id 2, alone
  dem::NeighborList nl;
  const dem::Bounds b{{0, 0, 0}, {0.01, 0.01, 0.01}};
  nl.build(p, {}, 1e-4, {}, b, 1);
  ASSERT_EQ(nl.pairs(), 1U);
  ASSERT_EQ(p.id[0], 0U);
  nl.xi[0] = {1e-6, 2e-6, 3e-6};
  std::swap(p.x[0], p.x[1]);  // the grains trade places: the sort puts id 1 first
  nl.build(p, {}, 1e-4, {}, b, 1);
  ASSERT_EQ(nl.pairs(), 1U);
  EXPECT_EQ(p.id[0], 1U);
  // The spring is antisymmetric in (i, j): seen from the new first grain it flips sign.
  EXPECT_EQ(nl.xi[0].x, -1e-6);
  EXPECT_EQ(nl.xi[0].y, -2e-6);
  EXPECT_EQ(nl.xi[0].z, -3e-6);
}

TEST(NeighborList, ContactHistorySurvivesGrainsLeavingAndArriving) {
  // ids 0-1 and 2-3 are listed pairs with history; grain 0 leaves (discharged) and grain 4
  // arrives next to 2 (a pair of a listed and a new grain); after that build grains 5 and 6
  // arrive (5 next to 4, and 6 next to 5: a pair of two new grains). Only the 2-3 spring may
  // survive, through both builds, with the sign of its orientation.
  dem::Particles p;
  p.add(0.0010, 0.001, 0.001, 5e-4, 2900.0);  // id 0
  p.add(0.0019, 0.001, 0.001, 5e-4, 2900.0);  // id 1
  p.add(0.0080, 0.001, 0.001, 5e-4, 2900.0);  // id 2
  p.add(0.0089, 0.001, 0.001, 5e-4, 2900.0);  // id 3
  dem::NeighborList nl;
  const dem::Bounds b{{0, 0, 0}, {0.01, 0.01, 0.01}};
  nl.build(p, {}, 1e-4, {}, b, 2);
  ASSERT_EQ(nl.pairs(), 2U);
  auto find = [&](std::uint32_t id_a, std::uint32_t id_b) -> int {
    for (std::size_t i = 0; i + 1 < nl.start.size(); ++i) {
      for (std::uint32_t k = nl.start[i]; k < nl.start[i + 1]; ++k) {
        const std::uint32_t u = p.id[i], v = p.id[nl.partner[k]];
        if ((u == id_a && v == id_b) || (u == id_b && v == id_a)) {
          return u == id_a ? static_cast<int>(k) + 1 : -(static_cast<int>(k) + 1);
        }
      }
    }
    return 0;
  };
  const int k01 = find(0, 1), k23 = find(2, 3);
  ASSERT_NE(k01, 0);
  ASSERT_NE(k23, 0);
  nl.xi[static_cast<std::size_t>(std::abs(k01) - 1)] = {4e-6, 5e-6, 6e-6};
  // Spring of the 2-3 pair as seen from grain 2.
  const dem::Vec3 xi23{1e-6, -2e-6, 3e-6};
  nl.xi[static_cast<std::size_t>(std::abs(k23) - 1)] = k23 > 0 ? xi23 : -xi23;

  p.active[0] = 0;                            // grain 0 left
  p.add(0.0071, 0.001, 0.001, 5e-4, 2900.0);  // id 4, next to 2
  nl.build(p, {}, 1e-4, {}, b, 2);            // drops grain 0
  ASSERT_EQ(p.size(), 4U);
  p.add(0.0062, 0.001, 0.001, 5e-4, 2900.0);  // id 5 (not 4 again: ids are never reused)
  p.add(0.0053, 0.001, 0.001, 5e-4, 2900.0);  // id 6
  EXPECT_EQ(p.id.back(), 6U);
  nl.build(p, {}, 1e-4, {}, b, 2);
  EXPECT_EQ(nl.pairs(), 4U);
  EXPECT_EQ(find(0, 1), 0);
  const int s23 = find(2, 3), s24 = find(2, 4), s45 = find(4, 5), s56 = find(5, 6);
  ASSERT_NE(s23, 0);
  ASSERT_NE(s24, 0);
  ASSERT_NE(s45, 0);
  ASSERT_NE(s56, 0);
  const dem::ContactHistory h23 = nl.history(static_cast<std::size_t>(std::abs(s23) - 1));
  const dem::Vec3 want = s23 > 0 ? xi23 : -xi23;
  EXPECT_EQ(h23.xi.x, want.x);
  EXPECT_EQ(h23.xi.y, want.y);
  EXPECT_EQ(h23.xi.z, want.z);
  for (const int s : {s24, s45, s56}) {
    const dem::ContactHistory h = nl.history(static_cast<std::size_t>(std::abs(s) - 1));
    EXPECT_EQ(h.xi.x, 0.0);
    EXPECT_EQ(h.xi.y, 0.0);
    EXPECT_EQ(h.xi.z, 0.0);
  }
  EXPECT_EQ(nl.touching[static_cast<std::size_t>(std::abs(s23) - 1)], 1);
  EXPECT_EQ(nl.touching[static_cast<std::size_t>(std::abs(s24) - 1)], 0);
}

TEST(NeighborList, ContactHistoryOfAPairThatMovedOutOfReachIsForgotten) {
  // 0-1 and 2-3 touch with history. Then 1 moves out of reach and 4 arrives on top of 0 (in a
  // higher cell: 0's new list holds a partner past 1's new index, where a search for 1 lands):
  // only 2-3 keeps its spring. At the next build 1 is back next to 0: a new contact, no spring.
  const dem::Bounds b{{0, 0, 0}, {0.01, 0.01, 0.01}};
  for (const int threads : {1, 2}) {
    SCOPED_TRACE(threads);
    dem::Particles p;
    p.add(0.0010, 0.001, 0.001, 5e-4, 2900.0);  // id 0
    p.add(0.0019, 0.001, 0.001, 5e-4, 2900.0);  // id 1
    p.add(0.0080, 0.001, 0.001, 5e-4, 2900.0);  // id 2
    p.add(0.0089, 0.001, 0.001, 5e-4, 2900.0);  // id 3
    auto place_1 = [&](double x) {              // grain id 1, wherever the last sort put it
      for (std::size_t i = 0; i < p.size(); ++i) {
        if (p.id[i] == 1) p.x[i] = x;
      }
    };
    dem::NeighborList nl;
    nl.build(p, {}, 1e-4, {}, b, threads);
    ASSERT_EQ(nl.pairs(), 2U);
    for (std::size_t k = 0; k < 2; ++k) nl.xi[k] = {1e-6, 0.0, 0.0};
    place_1(0.0050);                             // out of reach of every grain
    p.add(0.0010, 0.001, 0.0019, 5e-4, 2900.0);  // id 4, on top of 0
    nl.build(p, {}, 1e-4, {}, b, threads);
    ASSERT_EQ(nl.pairs(), 2U);
    for (std::size_t k = 0; k < 2; ++k) {
      const bool pair23 = p.id[nl.owner[k]] == 2;
      EXPECT_EQ(nl.xi[k].x, pair23 ? 1e-6 : 0.0)
          << "pair of ids " << p.id[nl.owner[k]] << ", " << p.id[nl.partner[k]];
      EXPECT_EQ(nl.touching[k], pair23 ? 1 : 0);
    }
    place_1(0.0019);  // back
    nl.build(p, {}, 1e-4, {}, b, threads);
    ASSERT_EQ(nl.pairs(), 3U);
    for (std::size_t k = 0; k < 3; ++k) {
      const bool pair23 = p.id[nl.owner[k]] == 2;
      EXPECT_EQ(nl.xi[k].x, pair23 ? 1e-6 : 0.0)
          << "pair of ids " << p.id[nl.owner[k]] << ", " << p.id[nl.partner[k]];
    }
  }
}

TEST(NeighborList, ARefusedBuildLeavesTheListAndItsHistory) {
  dem::Particles p;
  p.add(0.0010, 0.001, 0.001, 5e-4, 2900.0);
  p.add(0.0019, 0.001, 0.001, 5e-4, 2900.0);
  dem::NeighborList nl;
  const dem::Bounds b{{0, 0, 0}, {0.01, 0.01, 0.01}};
  dem::Periodic per;
  per.x = dem::PeriodicAxis{true, 0.0, 0.01};
  nl.build(p, {}, 1e-4, per, b, 1);
  ASSERT_EQ(nl.pairs(), 1U);
  nl.xi[0] = {1e-6, 2e-6, 3e-6};
  per.x = dem::PeriodicAxis{true, 0.0, 0.003};  // under 3 cells of 1.1 mm: refused
  EXPECT_THROW(nl.build(p, {}, 1e-4, per, b, 1), std::invalid_argument);
  ASSERT_EQ(nl.pairs(), 1U);
  EXPECT_EQ(nl.xi[0].x, 1e-6);
  EXPECT_EQ(nl.xi[0].z, 3e-6);
}

TEST(NeighborList, WallListsHoldEveryWallWithinReachAndNoOther) {
  // Grains scattered through a box with a one-sided plane, a tilted triangle (grains near its
  // plane but past its edges, and past its corners, are out of reach or not by the rim), a
  // floor with a hole (grains over the hole reach its rim) and a switched-off wall; each
  // grain's list against every wall's closest point, on 1 to 3 threads.
  std::vector<dem::Wall> walls;
  walls.push_back(dem::Wall::plane("side", {0.0, 0.0, 0.0}, {1.0, 0.0, 0.0}));
  walls.push_back(dem::Wall::polygon(
      "tri", {{0.002, 0.002, 0.004}, {0.008, 0.002, 0.006}, {0.004, 0.008, 0.005}}));
  walls.push_back(dem::Wall::floor_with_hole("floor", 0.0, 0.004, 0.006, 0.004, 0.006));
  walls.push_back(dem::Wall::plane("off", {0.0, 0.0, 0.005}, {0.0, 0.0, 1.0}));
  walls.back().enabled = false;
  const double skin = 2e-4;
  for (int threads : {1, 2, 3}) {
    dem::Particles p;
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(0.0, 0.01), d(4e-4, 6e-4);
    for (int k = 0; k < 3000; ++k) p.add(u(rng), u(rng), u(rng), d(rng), 2900.0);
    dem::NeighborList nl;
    nl.build(p, walls, skin, {}, dem::Bounds{{0, 0, 0}, {0.01, 0.01, 0.01}}, threads);
    ASSERT_EQ(nl.wstart.size(), p.size() + 1);
    std::size_t listed = 0, tri_near_plane_out = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const dem::Vec3 pos{p.x[i], p.y[i], p.z[i]};
      const double reach = p.r[i] + skin;
      std::vector<std::uint16_t> want;
      for (std::size_t w = 0; w < walls.size(); ++w) {
        dem::Vec3 c;
        if (!walls[w].closest_point(pos, c)) continue;
        const dem::Vec3 g = pos - c;
        if (dot(g, g) < reach * reach) {
          want.push_back(static_cast<std::uint16_t>(w));
        } else if (w == 1 && std::fabs(dot(pos - walls[1].point, walls[1].normal)) < reach) {
          ++tri_near_plane_out;  // near the triangle's plane, out of its reach: not listed
        }
      }
      const std::vector<std::uint16_t> got(nl.wlist.begin() + nl.wstart[i],
                                           nl.wlist.begin() + nl.wstart[i + 1]);
      ASSERT_EQ(got, want) << "grain " << i << ", " << threads << " threads";
      listed += got.size();
    }
    EXPECT_GT(listed, 300U);
    EXPECT_GT(tri_near_plane_out, 20U) << "the case tests the plane test's other side";
  }
}

TEST(NeighborList, ABuildInTheSteppingLoopFindsItsBuffersReady) {
  // A build leaves the buffers the next one swaps in with room for its lists, written once
  // (NeighborList::build, step 8): the builds after the first alternate between two buffer
  // sets and allocate nothing, the first of a run's stepping included.
  dem::Particles p;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 0.01);
  for (int k = 0; k < 2000; ++k) p.add(u(rng), u(rng), u(rng), 5e-4, 2900.0);
  const dem::Bounds b{{0, 0, 0}, {0.01, 0.01, 0.01}};
  dem::NeighborList nl;
  nl.build(p, {}, 2e-4, {}, b, 2);
  ASSERT_GT(nl.pairs(), 1000U);
  EXPECT_GE(nl.prev_xi_.capacity(), nl.xi.size());
  EXPECT_GE(nl.prev_partner_.capacity(), nl.partner.size());
  const std::set<const void*> buffers{nl.xi.data(),      nl.prev_xi_.data(),
                                      nl.partner.data(), nl.prev_partner_.data(),
                                      nl.m_roll.data(),  nl.prev_m_roll_.data()};
  for (int k = 0; k < 3; ++k) {
    for (std::size_t i = 0; i < p.size(); ++i) p.x[i] += 1e-6;  // a little drift
    nl.build(p, {}, 2e-4, {}, b, 2);
    for (const void* now :
         {static_cast<const void*>(nl.xi.data()), static_cast<const void*>(nl.partner.data()),
          static_cast<const void*>(nl.m_roll.data())}) {
      EXPECT_EQ(buffers.count(now), 1U) << "build " << k + 2 << " allocated a list";
    }
  }
}

TEST(Walls, ClosestPointsOfPlanePolygonAndHoledFloor) {
  const dem::Wall plane = dem::Wall::plane("p", {0, 0, 0}, {0, 0, 2});
  dem::Vec3 c;
  ASSERT_TRUE(plane.closest_point({1, 2, 3}, c));
  EXPECT_DOUBLE_EQ(c.z, 0.0);
  EXPECT_DOUBLE_EQ(c.x, 1.0);
  EXPECT_FALSE(plane.closest_point({1, 2, -1}, c));  // behind a one-sided plane
  const dem::Wall tri = dem::Wall::polygon("t", {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}});
  ASSERT_TRUE(tri.closest_point({0.2, 0.2, 0.5}, c));  // over the face
  EXPECT_DOUBLE_EQ(c.x, 0.2);
  EXPECT_DOUBLE_EQ(c.z, 0.0);
  ASSERT_TRUE(tri.closest_point({1, 1, 0}, c));  // beyond the hypotenuse: its midpoint
  EXPECT_NEAR(c.x, 0.5, 1e-15);
  EXPECT_NEAR(c.y, 0.5, 1e-15);
  ASSERT_TRUE(tri.closest_point({-1, -1, 0}, c));  // beyond a vertex
  EXPECT_DOUBLE_EQ(c.x, 0.0);
  EXPECT_DOUBLE_EQ(c.y, 0.0);
  dem::Wall floor = dem::Wall::floor_with_hole("f", 0.0, -1, 1, -1, 1);
  ASSERT_TRUE(floor.closest_point({0.5, 0.0, 0.2}, c));  // over the hole: nearest rim edge
  EXPECT_DOUBLE_EQ(c.x, 1.0);
  EXPECT_DOUBLE_EQ(c.z, 0.0);
  floor.hole_open = false;  // gate shut: a plain floor
  ASSERT_TRUE(floor.closest_point({0.5, 0.0, 0.2}, c));
  EXPECT_DOUBLE_EQ(c.x, 0.5);
  floor.enabled = false;
  EXPECT_FALSE(floor.closest_point({0.5, 0.0, 0.2}, c));
}

TEST(Gravity, ProfilesInterpolateLinearlyAndHoldOutsideTheTable) {
  const auto p = dem::GravityProfile::from_csv(temp_file("g1.csv", "t_s,g\n0,1.62\n1,19.62\n"));
  EXPECT_DOUBLE_EQ(p.at(0.5).z, -10.62);
  EXPECT_DOUBLE_EQ(p.at(-1.0).z, -1.62);
  EXPECT_DOUBLE_EQ(p.at(5.0).z, -19.62);
  const auto v =
      dem::GravityProfile::from_csv(temp_file("g3.csv", "t_s,gx,gy,gz\n0,1,0,-9\n2,3,0,-5\n"));
  EXPECT_DOUBLE_EQ(v.at(1.0).x, 2.0);
  EXPECT_DOUBLE_EQ(v.at(1.0).z, -7.0);
}

TEST(Gravity, BadProfileNamesTheLine) {
  try {
    (void)dem::GravityProfile::from_csv(temp_file("gbad.csv", "t_s,g\n0,1\n0.5,x\n"));
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(":3:"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)dem::GravityProfile::from_csv(temp_file("gbad2.csv", "t_s,g\n1,1\n0.5,2\n")),
               std::runtime_error);
}

TEST(SteadyFit, ExactLineGivesItsSlopeAndAZeroInterval) {
  std::vector<std::pair<double, double>> pts;
  for (int k = 0; k < 20; ++k) pts.emplace_back(0.1 * k, 0.003 * (0.1 * k) + 0.5);
  const auto f = dem::fit_line(pts);
  ASSERT_TRUE(f);
  EXPECT_NEAR(f->slope, 0.003, 1e-15);
  EXPECT_NEAR(f->slope_ci95, 0.0, 1e-12);
}

TEST(SteadyFit, SlopeAndIntervalMatchGslLinearFit) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, 1e-4);
  std::vector<double> t, m;
  std::vector<std::pair<double, double>> pts;
  for (int k = 0; k < 50; ++k) {
    t.push_back(0.01 * k);
    m.push_back(0.004 * 0.01 * k + noise(rng));
    pts.emplace_back(t.back(), m.back());
  }
  double c0, c1, cov00, cov01, cov11, sumsq;
  gsl_fit_linear(t.data(), 1, m.data(), 1, t.size(), &c0, &c1, &cov00, &cov01, &cov11, &sumsq);
  const auto f = dem::fit_line(pts);
  ASSERT_TRUE(f);
  EXPECT_NEAR(f->slope, c1, 1e-12);
  // t(0.975, 48) = 2.0106347546964454 (tables)
  EXPECT_NEAR(f->slope_ci95, 2.0106347546964454 * std::sqrt(cov11), 1e-7 * std::sqrt(cov11));
}

TEST(SteadyFit, UsesOnlyTheChosenFractionOfTheDischargedMass) {
  // Fast start (excluded), steady part at 2 kg/s between 20 % and 80 %, slow tail (excluded).
  std::vector<std::pair<double, double>> c;
  for (int k = 0; k <= 10; ++k) c.emplace_back(0.01 * k, 0.1 * k);  // 0..1 kg, 10 kg/s
  for (int k = 1; k <= 400; ++k) c.emplace_back(0.1 + 0.01 * k, 1.0 + 0.02 * k);  // ..9 kg
  for (int k = 1; k <= 10; ++k) c.emplace_back(4.1 + 0.1 * k, 9.0 + 0.1 * k);     // ..10 kg
  const auto f = dem::steady_rate_fit(c, 0.2, 0.8);
  ASSERT_TRUE(f);
  EXPECT_NEAR(f->slope, 2.0, 1e-9);
  EXPECT_GE(c.back().second * 0.2, 1.0);
}

TEST(CaseConfig, TomlFileSetsFieldsAndScenarioDefaults) {
  const auto cfg = dem::load_case_toml(
      temp_file("case.toml", "scenario = \"silo\"\nparticles = 321\ng_m_s2 = 3.71\nseed = 9\n"));
  EXPECT_EQ(cfg.scenario, "silo");
  EXPECT_EQ(cfg.particles, 321);
  EXPECT_DOUBLE_EQ(cfg.g_m_s2, 3.71);
  EXPECT_EQ(cfg.seed, 9U);
  EXPECT_DOUBLE_EQ(cfg.orifice_m, dem::default_case("silo").orifice_m);
  // Round trip through the JSON list of every input.
  const std::string j = dem::config_to_json(cfg);
  EXPECT_NE(j.find("\"particles\":321"), std::string::npos);
  EXPECT_NE(j.find("\"g_m_s2\":3.71"), std::string::npos);
}

TEST(CaseConfig, UnknownOrMistypedKeyIsNamed) {
  try {
    (void)dem::load_case_toml(temp_file("bad.toml", "partikles = 3\n"));
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("partikles"), std::string::npos) << e.what();
  }
  try {
    (void)dem::load_case_toml(temp_file("bad2.toml", "particles = \"many\"\n"));
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("particles"), std::string::npos) << e.what();
  }
}

TEST(CaseConfig, StepAboveTheLimitIsRefusedWithTheLimitInTheMessage) {
  dem::CaseConfig c;
  const dem::StepLimits lim = dem::step_limits(c);
  // t_c = pi sqrt(m_min / k) with d_min = 2 d / 2.6.
  const double d_min = 2e-3 / 2.6;
  const double m_min = 2900.0 * M_PI / 6.0 * d_min * d_min * d_min;
  EXPECT_NEAR(lim.t_contact_s, M_PI * std::sqrt(m_min / 1e4), 1e-18);
  c.dt_s = 2.0 * lim.dt_max_s;
  try {
    dem::validate(c);
    FAIL();
  } catch (const dem::ConfigError& e) {
    EXPECT_EQ(e.field(), "dt_s");
    char limit[64];
    std::snprintf(limit, sizeof limit, "%.17g", lim.dt_max_s);
    EXPECT_NE(std::string(e.what()).find(limit), std::string::npos) << e.what();
  }
  c.dt_s = 0.9 * lim.dt_max_s;
  EXPECT_NO_THROW(dem::validate(c));
}
