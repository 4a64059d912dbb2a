#include "dosekit/dem/case/scenario/hopper.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace dosekit::dem {

namespace {

// Trapezoid side of a square frustum between side a at z0 and side b at z1, on face `f`
// (0: +x, 1: -x, 2: +y, 3: -y).
Wall frustum_face(const std::string& name, int f, double a, double z0, double b, double z1) {
  const double ha = 0.5 * a, hb = 0.5 * b;
  std::vector<Vec3> v;
  switch (f) {
    case 0:
      v = {{ha, -ha, z0}, {ha, ha, z0}, {hb, hb, z1}, {hb, -hb, z1}};
      break;
    case 1:
      v = {{-ha, ha, z0}, {-ha, -ha, z0}, {-hb, -hb, z1}, {-hb, hb, z1}};
      break;
    case 2:
      v = {{ha, ha, z0}, {-ha, ha, z0}, {-hb, hb, z1}, {hb, hb, z1}};
      break;
    default:
      v = {{-ha, -ha, z0}, {ha, -ha, z0}, {hb, -hb, z1}, {-hb, -hb, z1}};
      break;
  }
  return Wall::polygon(name, v);
}

void box_sides(Scenario& sc, double w, bool y_sides) {
  const double h = 0.5 * w;
  sc.walls.push_back(Wall::plane("side-x+", {h, 0, 0}, {-1, 0, 0}));
  sc.walls.push_back(Wall::plane("side-x-", {-h, 0, 0}, {1, 0, 0}));
  if (y_sides) {
    sc.walls.push_back(Wall::plane("side-y+", {0, h, 0}, {0, -1, 0}));
    sc.walls.push_back(Wall::plane("side-y-", {0, -h, 0}, {0, 1, 0}));
  }
}

}  // namespace

Scenario build_scenario(const CaseConfig& cfg, double d_max) {
  Scenario sc;
  const double w = cfg.width_m, a = cfg.orifice_m, hw = 0.5 * cfg.width_m, ha = 0.5 * a;
  const double margin = 4.0 * d_max;
  if (cfg.scenario == "fig8") {
    const double hs = cfg.stage_height_m, b = cfg.stage1_out_m;
    for (int f = 0; f < 4; ++f) sc.walls.push_back(frustum_face("stage2", f, a, 0.0, b, hs));
    for (int f = 0; f < 4; ++f) sc.walls.push_back(frustum_face("stage1", f, b, hs, w, 2.0 * hs));
    box_sides(sc, w, true);
    sc.gate = sc.walls.size();
    sc.walls.push_back(
        Wall::polygon("gate", {{-ha, -ha, 0}, {ha, -ha, 0}, {ha, ha, 0}, {-ha, ha, 0}}));
    sc.straight_z0 = 2.0 * hs;
    sc.straight_area_m2 = w * w;
    sc.converging = {{0.0, a, a}, {hs, b, b}, {2.0 * hs, w, w}};
    sc.fill_x0 = sc.fill_y0 = -hw;
    sc.fill_x1 = sc.fill_y1 = hw;
    sc.fill_z0 = 2.0 * hs;
    sc.outlet_x0 = sc.outlet_y0 = -ha;
    sc.outlet_x1 = sc.outlet_y1 = ha;
  } else if (cfg.scenario == "silo") {
    sc.walls.push_back(Wall::floor_with_hole("floor", 0.0, -ha, ha, -ha, ha));
    sc.gate = 0;
    sc.gate_is_hole = true;
    sc.walls[0].hole_open = false;
    box_sides(sc, w, true);
    sc.straight_z0 = 0.0;
    sc.straight_area_m2 = w * w;
    sc.straight_has_floor = true;
    sc.fill_x0 = sc.fill_y0 = -hw;
    sc.fill_x1 = sc.fill_y1 = hw;
    sc.fill_z0 = 0.0;
    sc.outlet_x0 = sc.outlet_y0 = -ha;
    sc.outlet_x1 = sc.outlet_y1 = ha;
  } else if (cfg.scenario == "slot") {
    const double L = cfg.slot_thickness_m;
    sc.periodic.y = PeriodicAxis{true, -0.5 * L, 0.5 * L};
    const double y0 = -2.5 * L, y1 = 2.5 * L;  // walls overhang the periodic cell
    const double half = 0.5 * cfg.throat_angle_deg * std::numbers::pi / 180.0;
    const double zw = (hw - ha) / std::tan(half);
    sc.walls.push_back(
        Wall::polygon("wedge+", {{ha, y0, 0}, {ha, y1, 0}, {hw, y1, zw}, {hw, y0, zw}}));
    sc.walls.push_back(
        Wall::polygon("wedge-", {{-ha, y1, 0}, {-ha, y0, 0}, {-hw, y0, zw}, {-hw, y1, zw}}));
    box_sides(sc, w, false);
    sc.gate = sc.walls.size();
    sc.walls.push_back(
        Wall::polygon("gate", {{-ha, y0, 0}, {ha, y0, 0}, {ha, y1, 0}, {-ha, y1, 0}}));
    sc.straight_z0 = zw;
    sc.straight_area_m2 = w * L;
    sc.converging = {{0.0, a, L}, {zw, w, L}};
    sc.fill_x0 = -hw;
    sc.fill_x1 = hw;
    sc.fill_y0 = -0.5 * L;
    sc.fill_y1 = 0.5 * L;
    sc.fill_z0 = zw;
    sc.outlet_x0 = -ha;
    sc.outlet_x1 = ha;
    sc.outlet_all_y = true;
  } else {
    throw ConfigError("scenario",
                      "scenario must be fig8, slot or silo, got '" + cfg.scenario + "'");
  }
  sc.z_remove = -d_max;
  sc.bounds = Bounds{{-hw - margin, sc.fill_y0 - margin, sc.z_remove - margin},
                     {hw + margin, sc.fill_y1 + margin, 0.0}};  // top set after insertion
  if (sc.periodic.y.on) {
    sc.bounds.lo.y = sc.periodic.y.lo;
    sc.bounds.hi.y = sc.periodic.y.hi;
  }
  return sc;
}

SizeSampler::SizeSampler(double mean_m, double sd_rel, double ratio, std::uint64_t seed)
    : m_mean(mean_m), m_sd(sd_rel * mean_m), m_rng(seed) {
  m_min = 2.0 * mean_m / (1.0 + ratio);
  m_max = ratio * m_min;
}

double SizeSampler::uniform() {
  // 53 random bits -> [0, 1), independent of the standard library's distributions.
  return static_cast<double>(m_rng() >> 11) * 0x1.0p-53;
}

double SizeSampler::next() {
  if (m_sd <= 0.0) return m_mean;
  for (;;) {
    const double u1 = 1.0 - uniform();  // (0, 1]
    const double u2 = uniform();
    const double z = std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
    const double d = m_mean + m_sd * z;
    if (d >= m_min && d <= m_max) return d;
  }
}

std::vector<Grain> insert_grains(const Scenario& sc, std::size_t count, SizeSampler& sizes) {
  const double dmax = sizes.d_max();
  const double s = 1.1 * dmax;
  const auto nx = static_cast<std::size_t>(std::floor((sc.fill_x1 - sc.fill_x0) / s));
  const auto ny = static_cast<std::size_t>(std::floor((sc.fill_y1 - sc.fill_y0) / s));
  if (nx == 0 || ny == 0) throw ConfigError("width_m", "the box is narrower than one grain site");
  const double sx = (sc.fill_x1 - sc.fill_x0) / static_cast<double>(nx);
  const double sy = (sc.fill_y1 - sc.fill_y0) / static_cast<double>(ny);
  const double jitter = 0.5 * (std::min(sx, sy) - dmax);  // keeps pairs and walls clear
  const std::size_t per_layer = nx * ny;
  std::vector<Grain> out;
  out.reserve(count);
  for (std::size_t layer = 0; out.size() < count; ++layer) {
    std::vector<std::size_t> sites(per_layer);
    for (std::size_t k = 0; k < per_layer; ++k) sites[k] = k;
    if (count - out.size() < per_layer) {  // partial top layer: random sites (Fisher-Yates)
      for (std::size_t k = per_layer - 1; k > 0; --k) {
        const auto r = static_cast<std::size_t>(sizes.uniform() * static_cast<double>(k + 1));
        std::swap(sites[k], sites[std::min(r, k)]);
      }
    }
    const double z = sc.fill_z0 + 0.5 * s + static_cast<double>(layer) * s;
    for (std::size_t k = 0; k < per_layer && out.size() < count; ++k) {
      const std::size_t ix = sites[k] % nx, iy = sites[k] / nx;
      Grain g{};
      g.d = sizes.next();
      g.x = sc.fill_x0 + (static_cast<double>(ix) + 0.5) * sx +
            jitter * (2.0 * sizes.uniform() - 1.0);
      g.y = sc.fill_y0 + (static_cast<double>(iy) + 0.5) * sy +
            jitter * (2.0 * sizes.uniform() - 1.0);
      g.z = z + 0.5 * (s - dmax) * (2.0 * sizes.uniform() - 1.0);
      out.push_back(g);
    }
  }
  return out;
}

namespace {
// Volume of a sphere (centre zc, radius r) between z = a and z = b.
double sphere_slab_volume(double zc, double r, double a, double b) {
  auto below = [&](double h) {  // volume of the sphere below height h
    const double t = std::clamp(h - (zc - r), 0.0, 2.0 * r);
    return std::numbers::pi * t * t * (3.0 * r - t) / 3.0;
  };
  return below(b) - below(a);
}
}  // namespace

double hopper_volume(const Scenario& sc, double a, double b) {
  double v = 0.0;
  const double top = sc.converging.empty() ? sc.straight_z0 : sc.converging.back().z;
  for (std::size_t k = 0; k + 1 < sc.converging.size(); ++k) {
    const auto& p = sc.converging[k];
    const auto& q = sc.converging[k + 1];
    const double lo = std::max(a, p.z), hi = std::min(b, q.z);
    if (hi <= lo) continue;
    auto area = [&](double z) {
      const double t = (z - p.z) / (q.z - p.z);
      return (p.side_x + t * (q.side_x - p.side_x)) * (p.side_y + t * (q.side_y - p.side_y));
    };
    // Simpson's rule is exact for the quadratic area of a piece.
    v += (hi - lo) / 6.0 * (area(lo) + 4.0 * area(0.5 * (lo + hi)) + area(hi));
  }
  const double lo = std::max(a, top);
  if (b > lo) v += sc.straight_area_m2 * (b - lo);
  return v;
}

namespace {
// A bed that stays in the converging part (small fills of fig8 and slot) lies on sloped walls:
// its surface is far from level, so a slab up to the top grain would count the empty space
// above the flanks. Instead: solid fraction in slices d/2 thick from the outlet up; the bed's
// porosity is that of the contiguous run of slices, from the first one above the gate's wall
// layer, whose solid fraction is at least 90 % of the densest slice's (the filled core below
// the sloping surface). Fewer than two such slices: not measured (1).
double converging_bed_porosity(const Scenario& sc, const std::vector<Grain>& bed, double d_mean,
                               double z_top) {
  const double dz = 0.5 * d_mean;
  const auto n = static_cast<std::size_t>(std::ceil((z_top + d_mean) / dz));
  std::vector<double> solid(n, 0.0), volume(n, 0.0);
  for (std::size_t k = 0; k < n; ++k) volume[k] = hopper_volume(sc, k * dz, (k + 1) * dz);
  for (const auto& g : bed) {
    const double r = 0.5 * g.d;
    const auto k0 = static_cast<std::size_t>(std::max(0.0, std::floor((g.z - r) / dz)));
    for (std::size_t k = k0; k < n && k * dz < g.z + r; ++k) {
      solid[k] += sphere_slab_volume(g.z, r, k * dz, (k + 1) * dz);
    }
  }
  double densest = 0.0;
  for (std::size_t k = 1; k < n; ++k) densest = std::max(densest, solid[k] / volume[k]);
  std::size_t k = 1;
  while (k < n && solid[k] / volume[k] < 0.9 * densest) ++k;
  double vs = 0.0, vh = 0.0;
  std::size_t slices = 0;
  for (; k < n && solid[k] / volume[k] >= 0.9 * densest; ++k, ++slices) {
    vs += solid[k];
    vh += volume[k];
  }
  return slices >= 2 ? 1.0 - vs / vh : 1.0;
}
}  // namespace

double bed_porosity(const Scenario& sc, const std::vector<Grain>& bed, double d_mean) {
  if (bed.empty()) return 1.0;
  double z_top = -std::numeric_limits<double>::infinity();
  for (const auto& g : bed) z_top = std::max(z_top, g.z);
  if (!sc.converging.empty() && z_top - sc.straight_z0 < d_mean) {
    return converging_bed_porosity(sc, bed, d_mean, z_top);
  }
  double lo = sc.straight_z0 + (sc.straight_has_floor ? 2.0 * d_mean : 0.0);
  double hi = z_top - 2.0 * d_mean;
  if (hi - lo < d_mean) {  // shallow bed: whole straight section up to the top grain
    lo = sc.straight_z0;
    hi = z_top;
  }
  if (hi <= lo) return 1.0;
  // The core: 2 d from the side walls (not along a periodic axis), where the packing is the
  // bulk's; the layer at a flat wall is looser (porosity ~0.5 within d/2 of it). Spheres count
  // by their centre, their z-slab exactly: those that straddle the core's sides cancel on
  // average. A box too narrow for a core of 2 d is measured over its whole section.
  const double inset = 2.0 * d_mean;
  const double x0 = sc.fill_x0 + inset, x1 = sc.fill_x1 - inset;
  const double y0 = sc.periodic.y.on ? sc.fill_y0 : sc.fill_y0 + inset;
  const double y1 = sc.periodic.y.on ? sc.fill_y1 : sc.fill_y1 - inset;
  double v = 0.0;
  if (x1 - x0 < 2.0 * d_mean || y1 - y0 < 2.0 * d_mean) {
    for (const auto& g : bed) v += sphere_slab_volume(g.z, 0.5 * g.d, lo, hi);
    return 1.0 - v / hopper_volume(sc, lo, hi);
  }
  for (const auto& g : bed) {
    if (g.x >= x0 && g.x < x1 && g.y >= y0 && g.y < y1)
      v += sphere_slab_volume(g.z, 0.5 * g.d, lo, hi);
  }
  return 1.0 - v / ((x1 - x0) * (y1 - y0) * (hi - lo));
}

}  // namespace dosekit::dem
