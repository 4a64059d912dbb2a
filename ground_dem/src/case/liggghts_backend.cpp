// run_liggghts_case: CaseConfig -> LIGGGHTS deck + bed + STL -> mpirun -> CaseResult.
//
// The mapping of the case onto LIGGGHTS 3.8 (docs/scale-out.md, "What the deck says"):
//   * atom type 1 = grains, type 2 = walls (mesh/surface ... type 2), so that grain-grain and
//     grain-wall friction, damping and cohesion are separate entries of each peratomtypepair.
//   * linear law: `hooke/stiffness` with kn, kt = ratio kn; LIGGGHTS' dashpot is gamman m* v_n
//     (absolute_damping off) with one gamman per type pair, so gamman = 2 beta sqrt(kn / m*)
//     for two mean grains (m* = m/2) and for a mean grain on a wall (m* = m): the native law's
//     2 beta sqrt(kn m*) exactly for mean grains (restitution e), and e' with
//     ln e' / ln e ~ sqrt(m*/m*_mean) for others (the size spread is 10 % sd by default).
//   * hertz law: `hertz` with youngsModulus, poissonsRatio and coefficientRestitution: the same
//     Y*, G*, Tsuji damping as normal_hertz.hpp for every pair.
//   * rolling friction: `rolling_friction epsd2` (rolling_epsd.hpp is that model).
//   * SJKR: `cohesion sjkr` with cohesionEnergyDensity k_c (the strength set by bond_lunar
//     where given, as case_contact_law does), on grains and walls; vdW has no counterpart.
//   * gravity: `fix gravity` with the profile's first value while settling (as System, whose
//     profile clock starts at the opening), then equal-style variables of t = (step - s0) dt,
//     the profile's piecewise-linear g(t) held outside its range.
//   * the gate: its own mesh; at the opening the wall fix is made again without it (LIGGGHTS
//     allows one mesh wall fix), which drops the grain-wall contact histories there.
//   * discharge: the box floor is z_remove; LIGGGHTS drops atoms that leave a fixed boundary
//     (thermo_modify lost ignore), so the discharged mass is m0 + inserted - mass(all). The box
//     top is shrink-wrapped (fm) so that no grain is lost upwards.
//   * constant head: `fix insert/pack` keeps the grain count of a layer at the bed's top
//     (head_deck below); the native engine puts back each grain that leaves.
#include "dosekit/dem/case/liggghts_backend.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "dosekit/dem/case/config_fields.hpp"
#include "dosekit/dem/case/io.hpp"
#include "dosekit/dem/case/scenario/hopper.hpp"
#include "dosekit/dem/engine/gravity.hpp"

namespace dosekit::dem {

namespace {

namespace fs = std::filesystem;

// The shortest text that reads back as the same double (LIGGGHTS parses with atof).
std::string num(double v) {
  std::array<char, 32> buf{};
  const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  return {buf.data(), r.ptr};
}

struct Triangle {
  Vec3 a, b, c;
};

void add_quad(std::vector<Triangle>& t, Vec3 p0, Vec3 p1, Vec3 p2, Vec3 p3) {
  t.push_back({p0, p1, p2});
  t.push_back({p0, p2, p3});
}

// The box the deck's walls live in: x, y of the scenario's bounds, z from the outlet plane up.
struct MeshBox {
  double x0, x1, y0, y1, z0, z1;
};

// A wall as triangles inside `box`: a polygon as a fan, an infinite plane (always normal to an
// axis here) as the rectangle of the box it cuts, a floor with a hole as the four rectangles
// around the hole (the hole itself, shut, is the gate: `hole_as_gate`).
void wall_triangles(const Wall& w, const MeshBox& b, std::vector<Triangle>& t, bool hole_as_gate) {
  switch (w.kind) {
    case Wall::Kind::polygon:
      for (std::size_t k = 1; k + 1 < w.vertices.size(); ++k)
        t.push_back({w.vertices[0], w.vertices[k], w.vertices[k + 1]});
      return;
    case Wall::Kind::plane: {
      const Vec3 n = w.normal, p = w.point;
      if (std::abs(n.x) == 1.0) {
        add_quad(t, {p.x, b.y0, b.z0}, {p.x, b.y1, b.z0}, {p.x, b.y1, b.z1}, {p.x, b.y0, b.z1});
      } else if (std::abs(n.y) == 1.0) {
        add_quad(t, {b.x0, p.y, b.z0}, {b.x1, p.y, b.z0}, {b.x1, p.y, b.z1}, {b.x0, p.y, b.z1});
      } else if (std::abs(n.z) == 1.0) {
        add_quad(t, {b.x0, b.y0, p.z}, {b.x1, b.y0, p.z}, {b.x1, b.y1, p.z}, {b.x0, b.y1, p.z});
      } else {
        throw std::logic_error("wall '" + w.name + "': only axis-normal planes become meshes");
      }
      return;
    }
    case Wall::Kind::plane_with_hole: {
      const double z = w.point.z, hx0 = w.hole_x0, hx1 = w.hole_x1, hy0 = w.hole_y0,
                   hy1 = w.hole_y1;
      if (hole_as_gate) {
        add_quad(t, {hx0, hy0, z}, {hx1, hy0, z}, {hx1, hy1, z}, {hx0, hy1, z});
        return;
      }
      add_quad(t, {b.x0, b.y0, z}, {hx0, b.y0, z}, {hx0, b.y1, z}, {b.x0, b.y1, z});
      add_quad(t, {hx1, b.y0, z}, {b.x1, b.y0, z}, {b.x1, b.y1, z}, {hx1, b.y1, z});
      add_quad(t, {hx0, b.y0, z}, {hx1, b.y0, z}, {hx1, hy0, z}, {hx0, hy0, z});
      add_quad(t, {hx0, hy1, z}, {hx1, hy1, z}, {hx1, b.y1, z}, {hx0, b.y1, z});
      return;
    }
  }
}

std::string stl_text(const std::string& name, const std::vector<Triangle>& tris) {
  std::string s = "solid " + name + "\n";
  for (const Triangle& t : tris) {
    Vec3 n = cross(t.b - t.a, t.c - t.a);
    const double len = norm(n);
    if (len > 0.0) n = (1.0 / len) * n;
    s += " facet normal " + num(n.x) + " " + num(n.y) + " " + num(n.z) + "\n  outer loop\n";
    for (const Vec3& v : {t.a, t.b, t.c})
      s += "   vertex " + num(v.x) + " " + num(v.y) + " " + num(v.z) + "\n";
    s += "  endloop\n endfacet\n";
  }
  return s + "endsolid " + name + "\n";
}

// One equal-style variable per piece of a piecewise-linear component c(t) of the profile, and
// their sum (in groups of 16, so that no line grows with the profile's length):
//   c(t) = c_0 + sum_k s_k ((t > t_k)(t < t_k+1)(t - t_k) + (t >= t_k+1)(t_k+1 - t_k)),
// s_k the slope of piece k: c_0 before t_0, linear between points, the last value after.
std::string profile_component(const std::string& name, const std::vector<double>& t,
                              const std::vector<double>& v, std::string& deck) {
  bool constant = true;
  for (const double x : v) constant = constant && x == v.front();
  if (constant || t.size() < 2) return num(v.front());
  std::vector<std::string> terms;
  for (std::size_t k = 0; k + 1 < t.size(); ++k) {
    const double dt = t[k + 1] - t[k];
    const double slope = (v[k + 1] - v[k]) / dt;
    if (slope == 0.0) continue;
    const std::string a = num(t[k]), b = num(t[k + 1]);
    const std::string piece = name + "_" + std::to_string(k);
    deck += "variable " + piece + " equal " + num(slope) + "*((v_tg>" + a + ")*(v_tg<" + b +
            ")*(v_tg-" + a + ")+(v_tg>=" + b + ")*" + num(dt) + ")\n";
    terms.push_back("v_" + piece);
  }
  for (int level = 0; terms.size() > 16; ++level) {
    std::vector<std::string> sums;
    for (std::size_t k = 0; k < terms.size(); k += 16) {
      const std::string s = name + "_s" + std::to_string(level) + "_" + std::to_string(k / 16);
      std::string expr;
      for (std::size_t j = k; j < std::min(terms.size(), k + 16); ++j)
        expr += (j == k ? "" : "+") + terms[j];
      deck += "variable " + s + " equal " + expr + "\n";
      sums.push_back("v_" + s);
    }
    terms = std::move(sums);
  }
  std::string expr = num(v.front());
  for (const std::string& term : terms) expr += "+" + term;
  deck += "variable " + name + " equal " + expr + "\n";
  return "v_" + name;
}

std::string pair_matrix(double grain_grain, double grain_wall) {
  return "2 " + num(grain_grain) + " " + num(grain_wall) + " " + num(grain_wall) + " " +
         num(grain_wall);
}

// PATH lookup of an executable (a name with a slash is taken as a path).
bool on_path(const std::string& exe) {
  if (exe.find('/') != std::string::npos) return ::access(exe.c_str(), X_OK) == 0;
  const char* path = std::getenv("PATH");
  if (path == nullptr) return false;
  std::stringstream dirs(path);
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    if (dir.empty()) dir = ".";
    const std::string full = dir + "/" + exe;
    if (::access(full.c_str(), X_OK) == 0 && !fs::is_directory(full)) return true;
  }
  return false;
}

std::string first_word(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return {};
  return s.substr(b, s.find_first_of(" \t", b) - b);
}

std::string shell_quote(const std::string& s) {
  std::string o = "'";
  for (const char ch : s) o += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
  return o + "'";
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct Dump {
  std::uint64_t step = 0;
  std::vector<Grain> grains;
};
// A LIGGGHTS `dump custom ... id radius x y z` file of one snapshot.
Dump read_dump(const fs::path& p) {
  std::ifstream in(p);
  if (!in) throw std::runtime_error("LIGGGHTS wrote no " + p.string());
  Dump d;
  std::string line;
  std::size_t atoms = 0;
  while (std::getline(in, line)) {
    if (line.rfind("ITEM: TIMESTEP", 0) == 0) {
      in >> d.step;
    } else if (line.rfind("ITEM: NUMBER OF ATOMS", 0) == 0) {
      in >> atoms;
    } else if (line.rfind("ITEM: ATOMS", 0) == 0) {
      for (std::size_t k = 0; k < atoms; ++k) {
        long id = 0;
        double r = 0, x = 0, y = 0, z = 0;
        if (!(in >> id >> r >> x >> y >> z)) throw std::runtime_error(p.string() + ": truncated");
        d.grains.push_back({x, y, z, 2.0 * r});
      }
    }
  }
  return d;
}

struct Prepared {
  CaseConfig cfg;
  Scenario sc;
  std::vector<Grain> bed;
  GravityProfile gravity;
  double d_max = 0.0, dt = 0.0;
  StepLimits lim{};
  double settle_min_t = 0.0;
};

Prepared prepare(const CaseConfig& cfg) {
  validate(cfg);
  check_liggghts_case(cfg);
  Prepared p;
  p.cfg = cfg;
  p.lim = step_limits(cfg);
  const double d_min = 2.0 * cfg.diameter_m / (1.0 + cfg.size_ratio);
  p.d_max = cfg.size_ratio * d_min;
  p.sc = build_scenario(cfg, p.d_max);
  p.dt = cfg.dt_s > 0.0 ? cfg.dt_s : p.lim.dt_auto_s;
  p.gravity = cfg.g_profile_csv.empty() ? GravityProfile::constant({0.0, 0.0, -cfg.g_m_s2})
                                        : GravityProfile::from_csv(cfg.g_profile_csv);
  if (p.gravity.max_magnitude() <= 0.0)
    throw ConfigError("g_profile_csv", "gravity is zero everywhere");
  if (!cfg.init_bed_csv.empty()) {
    p.bed = read_bed_csv(cfg.init_bed_csv);
  } else {
    SizeSampler sizes(cfg.diameter_m, cfg.diameter_sd_rel, cfg.size_ratio, cfg.seed);
    const std::int64_t count = cfg.particles > 0 ? cfg.particles : head_fill_grains(cfg);
    p.bed = insert_grains(p.sc, static_cast<std::size_t>(count), sizes);
  }
  if (p.bed.empty()) throw ConfigError("init_bed_csv", "the bed has no grains");
  double z_top = 0.0;
  for (const Grain& g : p.bed) z_top = std::max(z_top, g.z);
  if (cfg.head_m > 0.0 && !cfg.init_bed_csv.empty() && z_top + 0.5 * cfg.diameter_m < cfg.head_m) {
    throw ConfigError("head_m", "the bed in '" + cfg.init_bed_csv + "' reaches " +
                                    num(z_top + 0.5 * cfg.diameter_m) + " m, below the head of " +
                                    num(cfg.head_m) + " m");
  }
  p.sc.bounds.hi.z = z_top + 4.0 * p.d_max;
  const double g0 = norm(p.gravity.at(0.0));
  p.settle_min_t =
      cfg.init_bed_csv.empty() && g0 > 0.0 ? std::sqrt(2.0 * std::max(z_top, p.d_max) / g0) : 0.0;
  return p;
}

double d_min_m(const CaseConfig& c) {
  return 2.0 * c.diameter_m / (1.0 + c.size_ratio);
}

std::string contact_args(const CaseConfig& c) {
  std::string s = c.contact == ContactLaw::hertz ? "hertz" : "hooke/stiffness";
  s += " tangential history";
  // LIGGGHTS' keyword order: model, tangential, cohesion, rolling_friction.
  if (c.cohesion_model == CohesionModel::sjkr) s += " cohesion sjkr";
  if (c.rolling_friction > 0.0) s += " rolling_friction epsd2";
  return s;
}

constexpr const char* kRunDir = "liggghts";

// The constant head (CaseConfig::head_m) as LIGGGHTS says it, written after the opening.
// The native engine puts back every grain that leaves, at rest, one d_max above the bed; the
// deck keeps the number of grain centres in a layer at the top of the bed at its count at the
// opening: `fix insert/pack ... particles_in_region N0` in a block across the fill footprint
// from head_m - d_max/2 (not below the straight box) to 2 d_max above the settled top, refilled
// every sqrt(2 d_max / g) (the native engine's batch period), at rest, without overlaps
// (overlapcheck, all_in). The grains come from the bed's own sizes: up to 8 classes of equal
// width between its smallest and largest grain, each its class's mean diameter, in the number
// shares of the bed (particledistribution/discrete/numberbased). f_ins[1], f_ins[2]: grains
// and mass put in, so the discharged mass is m0 + f_ins[2] - mass(all).
void head_deck(const Prepared& p, std::string& d) {
  const CaseConfig& c = p.cfg;
  const Scenario& sc = p.sc;
  double lo = p.bed.front().d, hi = lo;
  for (const Grain& g : p.bed) {
    lo = std::min(lo, g.d);
    hi = std::max(hi, g.d);
  }
  constexpr std::size_t kMaxClasses = 8;
  const std::size_t classes = hi > lo * (1.0 + 1e-9) ? kMaxClasses : 1;
  std::array<double, kMaxClasses> sum{};
  std::array<std::size_t, kMaxClasses> n{};
  for (const Grain& g : p.bed) {
    const auto k = std::min<std::size_t>(
        classes - 1, classes == 1 ? 0 : static_cast<std::size_t>((g.d - lo) / (hi - lo) * classes));
    sum[k] += g.d;
    ++n[k];
  }
  // Seeds: LIGGGHTS asks for primes above 10,000, one per random stream.
  constexpr std::array<int, kMaxClasses + 2> kPrimes{10007, 10009, 10037, 10039, 10061,
                                                     10067, 10069, 10079, 10091, 10093};
  std::string dist;
  std::size_t used = 0;
  for (std::size_t k = 0; k < classes; ++k) {
    if (n[k] == 0) continue;
    const std::string id = "head_t" + std::to_string(k);
    d += "fix " + id + " all particletemplate/sphere " + std::to_string(kPrimes[used]) +
         " atom_type 1 density constant " + num(c.density_kg_m3) + " radius constant " +
         num(0.5 * sum[k] / static_cast<double>(n[k])) + "\n";
    dist += " " + id + " " + num(static_cast<double>(n[k]) / static_cast<double>(p.bed.size()));
    ++used;
  }
  d += "fix head_pdd all particledistribution/discrete/numberbased " +
       std::to_string(kPrimes[kMaxClasses]) + " " + std::to_string(used) + dist + "\n";
  const double pad = 1e-3 * p.d_max;
  const double z0 = std::max(c.head_m - 0.5 * p.d_max, sc.straight_z0 + pad);
  // The top: 2 d_max above the settled bed's highest grain (centre + d_max / 2), or above the head.
  d += "variable head_zc equal bound(all,zmax)+" + num(0.5 * p.d_max) + "\n";
  d += "variable head_zt equal ${head_zc}\n";
  d += "variable head_z1 equal (v_head_zt>=" + num(c.head_m) + ")*v_head_zt+(v_head_zt<" +
       num(c.head_m) + ")*" + num(c.head_m) + "+" + num(2.0 * p.d_max) + "\n";
  d += "region head_layer block " + num(sc.fill_x0 + pad) + " " + num(sc.fill_x1 - pad) + " " +
       num(sc.fill_y0 + pad) + " " + num(sc.fill_y1 - pad) + " " + num(z0) +
       " ${head_z1} units box\n";
  d += "variable head_n equal count(all,head_layer)\nvariable head_n0 equal ${head_n}\n";
  const double g_open = norm(p.gravity.at(0.0));
  const auto every =
      std::max<std::int64_t>(1, std::llround(std::sqrt(2.0 * p.d_max / g_open) / p.dt));
  d += "fix ins all insert/pack seed " + std::to_string(kPrimes[kMaxClasses + 1]) +
       " distributiontemplate head_pdd verbose no maxattempt 200 insert_every " +
       std::to_string(every) +
       " overlapcheck yes all_in yes vel constant 0 0 0 particles_in_region ${head_n0} region "
       "head_layer\n";
  d += "variable mins equal f_ins[2]\nvariable nins equal f_ins[1]\n";
}

}  // namespace

const std::string& LiggghtsInputs::text(const std::string& name) const {
  for (const auto& [n, t] : files) {
    if (n == name) return t;
  }
  throw std::out_of_range("no LIGGGHTS input named '" + name + "'");
}

void check_liggghts_case(const CaseConfig& c) {
  if (c.engine != "liggghts") return;
  if (c.scenario == "slot") {
    throw ConfigError("scenario",
                      "the liggghts engine runs fig8 and silo; slot's walls overhang its periodic "
                      "axis, which the deck does not write");
  }
  if (c.cohesion_model == CohesionModel::vdw) {
    throw ConfigError("cohesion_model",
                      "vdw (van der Waals) has no LIGGGHTS counterpart; the liggghts engine "
                      "takes none or sjkr");
  }
  if (c.threads != 1) {
    throw ConfigError("threads", "the liggghts engine runs on MPI ranks (ranks), not threads");
  }
  if (c.checkpoint_every > 0) {
    throw ConfigError("checkpoint_every", "the liggghts engine writes no dosekit checkpoints");
  }
  if (c.vtk_every > 0) {
    throw ConfigError("vtk_every", "the liggghts engine writes no VTK frames");
  }
  if (c.kill_after_steps > 0) {
    throw ConfigError("kill_after_steps", "a test hook of the native engine");
  }
}

void check_liggghts_installed(const CaseConfig& c) {
  if (!on_path("liggghts")) {
    throw ConfigError("engine",
                      "liggghts needs the LIGGGHTS executable `liggghts` on PATH (Debian: "
                      "apt-get install liggghts)");
  }
  const std::string launcher = first_word(c.mpirun);
  if (launcher.empty() || !on_path(launcher)) {
    throw ConfigError("mpirun", "the MPI launcher '" + launcher +
                                    "' is not on PATH (Debian: apt-get install openmpi-bin, or "
                                    "name another launcher)");
  }
}

namespace {

LiggghtsInputs make_inputs(const Prepared& p) {
  const CaseConfig& c = p.cfg;
  const Scenario& sc = p.sc;
  LiggghtsInputs in;
  in.grains = p.bed.size();
  in.dt_s = p.dt;
  in.z_remove_m = sc.z_remove;

  // Domain: the scenario's cell-grid box but with its floor at z_remove (atoms below it leave);
  // the meshes stop a hair inside it.
  const double pad = 1e-3 * p.d_max;
  const MeshBox mesh{
      sc.bounds.lo.x + pad, sc.bounds.hi.x - pad, sc.bounds.lo.y + pad, sc.bounds.hi.y - pad, 0.0,
      sc.bounds.hi.z - pad};
  std::vector<Triangle> walls, gate;
  for (std::size_t k = 0; k < sc.walls.size(); ++k) {
    const Wall& w = sc.walls[k];
    if (k == sc.gate && !sc.gate_is_hole) {
      wall_triangles(w, mesh, gate, false);
    } else {
      wall_triangles(w, mesh, walls, false);
      if (k == sc.gate) wall_triangles(w, mesh, gate, true);
    }
  }
  in.files.emplace_back("walls.stl", stl_text("walls", walls));
  in.files.emplace_back("gate.stl", stl_text("gate", gate));

  std::string data = "dosekit " + c.scenario + " bed (atom type 1 grains, 2 walls)\n\n";
  data += std::to_string(p.bed.size()) + " atoms\n2 atom types\n\n";
  data += num(sc.bounds.lo.x) + " " + num(sc.bounds.hi.x) + " xlo xhi\n";
  data += num(sc.bounds.lo.y) + " " + num(sc.bounds.hi.y) + " ylo yhi\n";
  data += num(sc.z_remove) + " " + num(sc.bounds.hi.z) + " zlo zhi\n\nAtoms\n\n";
  double mass = 0.0;
  for (std::size_t i = 0; i < p.bed.size(); ++i) {  // atom-ID type diameter density x y z
    const Grain& g = p.bed[i];
    data += std::to_string(i + 1) + " 1 " + num(g.d) + " " + num(c.density_kg_m3) + " " + num(g.x) +
            " " + num(g.y) + " " + num(g.z) + "\n";
    mass += c.density_kg_m3 * std::numbers::pi / 6.0 * g.d * g.d * g.d;
  }
  in.files.emplace_back("bed.data", data);

  const ContactModel law = case_contact_law(c, c.friction);
  const double beta = damping_ratio_from_restitution(c.restitution);
  const double m = mean_grain_mass_kg(c);
  const std::string model = contact_args(c);
  std::string d;
  d += "# dosekit " + std::string(code_version()) + ": the " + c.scenario +
       " case as a LIGGGHTS 3.8 deck (dosekit dem run --engine liggghts; "
       "ground_dem/src/case/liggghts_backend.cpp says how each input maps)\n";
  d += "atom_style granular\natom_modify map array\nboundary f f fm\nnewton off\n";
  d += "communicate single vel yes\nunits si\nread_data bed.data\n";
  d += "neighbor " + num(c.skin_rel * c.diameter_m) + " bin\nneigh_modify delay 0\n";
  d += "# materials: atom type 1 = grains, 2 = walls\n";
  if (c.contact == ContactLaw::hertz) {
    // LIGGGHTS refuses E < 5e6 Pa in SI units as a likely typo unless told it is meant.
    if (c.young_pa < 5e6) d += "soft_particles yes\n";
    d += "fix m1 all property/global youngsModulus peratomtype " + num(c.young_pa) + " " +
         num(c.young_pa) + "\n";
    d += "fix m2 all property/global poissonsRatio peratomtype " + num(c.poisson) + " " +
         num(c.poisson) + "\n";
    d += "fix m3 all property/global coefficientRestitution peratomtypepair " +
         pair_matrix(c.restitution, c.restitution) + "\n";
  } else {
    // gamman m* = 2 beta sqrt(kn m*) for two mean grains (m* = m/2) and grain-wall (m* = m).
    const double kn = c.stiffness_n_m, kt = c.stiffness_n_m * c.tangential_stiffness_ratio;
    d += "fix m1 all property/global kn peratomtypepair " + pair_matrix(kn, kn) + "\n";
    d += "fix m2 all property/global kt peratomtypepair " + pair_matrix(kt, kt) + "\n";
    d += "fix m3 all property/global gamman peratomtypepair " +
         pair_matrix(2.0 * beta * std::sqrt(kn / (0.5 * m)), 2.0 * beta * std::sqrt(kn / m)) + "\n";
    d += "fix m4 all property/global gammat peratomtypepair " +
         pair_matrix(2.0 * beta * std::sqrt(kt / (0.5 * m)), 2.0 * beta * std::sqrt(kt / m)) + "\n";
  }
  d += "fix m5 all property/global coefficientFriction peratomtypepair " +
       pair_matrix(c.friction, c.wall_friction) + "\n";
  if (c.rolling_friction > 0.0) {
    d += "fix m6 all property/global coefficientRollingFriction peratomtypepair " +
         pair_matrix(c.rolling_friction, c.rolling_friction) + "\n";
  }
  if (c.cohesion_model == CohesionModel::sjkr) {
    const double kc = law.cohesion.energy_density_j_m3;
    d += "fix m7 all property/global cohesionEnergyDensity peratomtypepair " + pair_matrix(kc, kc) +
         "\n";
  }
  d += "pair_style gran model " + model + "\npair_coeff * *\n";
  d += "timestep " + num(p.dt) + "\n";
  const Vec3 g_settle = p.gravity.values().front();
  const double g_settle_abs = norm(g_settle);
  d += "fix grav all gravity " + num(g_settle_abs) + " vector " +
       (g_settle_abs > 0.0 ? num(g_settle.x / g_settle_abs) + " " + num(g_settle.y / g_settle_abs) +
                                 " " + num(g_settle.z / g_settle_abs)
                           : std::string("0 0 -1")) +
       "\n";
  d += "fix walls_mesh all mesh/surface file walls.stl type 2\n";
  d += "fix gate_mesh all mesh/surface file gate.stl type 2\n";
  // One wall/gran fix takes every mesh (LIGGGHTS 3.8 allows one of type mesh).
  const std::string wall_fix = "fix walls all wall/gran model " + model + " mesh n_meshes ";
  d += wall_fix + "2 meshes walls_mesh gate_mesh\n";
  d += "fix integr all nve/sphere\n";
  d += "compute rke all erotate/sphere\n";
  d += "variable mall equal mass(all)\nvariable na equal atoms\n";
  d += "variable ket equal ke+c_rke\nvariable tsim equal step*" + num(p.dt) + "\n";
  d += "variable mout equal 0\n";
  d += "thermo_style custom step atoms v_mout ke c_rke\n";
  // Settling with the gate shut: the native engine's test (KE below settle_ke_rel M g d, after
  // settle_min_t, or settle_t_max_s) every `settle_every` steps (~1 ms, a multiple of 200).
  const auto per_ms = static_cast<std::int64_t>(std::llround(1e-3 / p.dt / 200.0));
  const std::int64_t settle_every = 200 * std::max<std::int64_t>(1, per_ms);
  const double ke_calm = c.settle_ke_rel * mass * norm(p.gravity.at(0.0)) * c.diameter_m;
  d += "thermo " + std::to_string(settle_every) + "\nthermo_modify lost ignore norm no\n";
  d += "run " + std::to_string(settle_every) + " post no\n";
  d += "label settle\n";
  d += "if \"${ket} < " + num(ke_calm) + " && ${tsim} >= " + num(p.settle_min_t) +
       "\" then \"jump SELF settled\"\n";
  d += "if \"${tsim} >= " + num(c.settle_t_max_s) + "\" then \"jump SELF settled\"\n";
  d += "run " + std::to_string(settle_every) + " pre no post no\n";
  d += "jump SELF settle\nlabel settled\n";
  // The opening: the settled bed, its mass, the step s0 of the opening.
  d += "variable st equal step\nvariable s0 equal ${st}\nvariable m0 equal ${mall}\n";
  d += "dump open all custom 1 open.dump id radius x y z\nrun 0 post no\nundump open\n";
  d += "unfix walls\nunfix gate_mesh\n" + wall_fix + "1 meshes walls_mesh\n";
  if (c.head_m > 0.0) {
    head_deck(p, d);
  } else {
    d += "variable mins equal 0\nvariable nins equal 0\n";
  }
  d += "variable tg equal (step-${s0})*" + num(p.dt) + "\n";
  if (p.gravity.times().size() > 1) {
    std::vector<double> gx, gy, gz;
    for (const Vec3& v : p.gravity.values()) {
      gx.push_back(v.x);
      gy.push_back(v.y);
      gz.push_back(v.z);
    }
    const auto& t = p.gravity.times();
    const std::string ex = profile_component("gx", t, gx, d);
    const std::string ey = profile_component("gy", t, gy, d);
    const std::string ez = profile_component("gz", t, gz, d);
    auto ref = [](const std::string& e) { return e.rfind("v_", 0) == 0 ? e : "(" + e + ")"; };
    d += "variable gm equal sqrt(" + ref(ex) + "^2+" + ref(ey) + "^2+" + ref(ez) + "^2)\n";
    // LIGGGHTS normalises the direction: keep it nonzero where g(t) = 0 (then the force is 0).
    d += "variable gdz equal " + ref(ez) + "-(v_gm==0)\n";
    d += "unfix grav\nfix grav all gravity v_gm vector " + ex + " " + ey + " v_gdz\n";
  }
  d += "variable mout equal ${m0}+v_mins-mass(all)\n";
  const auto rec_every = std::max<std::int64_t>(1, std::llround(1e-4 / p.dt));
  // mass(all) is a sum whose order changes with the atoms' order: a fall smaller than a
  // quarter of the lightest grain is rounding, not a grain leaving.
  const double mass_noise =
      0.25 * c.density_kg_m3 * std::numbers::pi / 6.0 * d_min_m(c) * d_min_m(c) * d_min_m(c);
  const auto chunk = std::max<std::int64_t>(1, std::llround(1e-2 / p.dt));
  d += "fix rec all print " + std::to_string(rec_every) +
       " \"${tg} ${mall} ${mins} ${nins}\" file discharge.txt screen no title \"# t_s "
       "mass_in_box_kg mass_inserted_kg grains_inserted\"\n";
  d += "thermo " + std::to_string(chunk) + "\n";
  // (if takes numbers only: the time since the last fall of mass is a variable of its own)
  d += "variable mprev equal 0\nvariable tlast equal 0\nvariable quiet equal v_tg-v_tlast\n";
  d += "variable mfall equal v_mout-v_mprev\n";
  d += "run " + std::to_string(chunk) + " post no\n";
  d += "label discharge\n";
  d += "if \"${na} == 0\" then \"jump SELF done\"\n";
  d += "if \"${tg} >= " + num(c.t_max_s) + "\" then \"jump SELF done\"\n";
  d += "if \"${mfall} > " + num(mass_noise) +
       "\" then \"variable tlast equal ${tg}\" \"variable mprev equal ${mout}\"\n";
  d += "if \"${quiet} > " + num(c.jam_window_s) + "\" then \"jump SELF done\"\n";
  d += "run " + std::to_string(chunk) + " pre no post no\n";
  d += "jump SELF discharge\nlabel done\n";
  // The grains left (none when empty: LIGGGHTS cannot set up a run without atoms).
  d += "if \"${na} == 0\" then \"jump SELF finished\"\n";
  d += "dump final all custom 1 final.dump id radius x y z\nrun 0 post no\nlabel finished\n";
  in.files.insert(in.files.begin(), {"in.case", d});
  return in;
}

}  // namespace

LiggghtsInputs liggghts_inputs(const CaseConfig& cfg) {
  return make_inputs(prepare(cfg));
}

CaseResult run_liggghts_case(const CaseConfig& cfg, const ProgressFn& progress) {
  validate(cfg);
  check_liggghts_case(cfg);
  check_liggghts_installed(cfg);  // before the bed is built: that can be 10^7 grains
  const Prepared p = prepare(cfg);
  const LiggghtsInputs in = make_inputs(p);
  const CaseConfig& c = p.cfg;

  fs::path dir;
  bool temporary = false;
  if (!c.out_dir.empty()) {
    dir = fs::path(c.out_dir) / kRunDir;
    fs::create_directories(dir);
    for (const char* stale : {"discharge.txt", "open.dump", "final.dump", "liggghts.log"})
      fs::remove(dir / stale);
  } else {
    std::string tmpl = (fs::temp_directory_path() / "dosekit-liggghts-XXXXXX").string();
    if (::mkdtemp(tmpl.data()) == nullptr)
      throw std::runtime_error("cannot make a temporary directory for LIGGGHTS");
    dir = tmpl;
    temporary = true;
  }
  struct Cleanup {
    fs::path dir;
    bool on;
    ~Cleanup() {
      std::error_code ec;
      if (on) fs::remove_all(dir, ec);
    }
  } cleanup{dir, temporary};
  for (const auto& [name, text] : in.files) {
    std::ofstream out(dir / name, std::ios::binary);
    out << text;
    if (!out) throw std::runtime_error("cannot write " + (dir / name).string());
  }

  // Open MPI refuses root without these; over-subscription when more ranks than cores.
  if (::geteuid() == 0) {
    ::setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 0);
    ::setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 0);
  }
  if (static_cast<unsigned>(c.ranks) > std::max(1U, std::thread::hardware_concurrency()))
    ::setenv("OMPI_MCA_rmaps_base_oversubscribe", "1", 0);
  const std::string cmd = "cd " + shell_quote(dir.string()) + " && " + c.mpirun + " -np " +
                          std::to_string(c.ranks) +
                          " liggghts -in in.case -log liggghts.log -echo none 2>&1";

  using clock = std::chrono::steady_clock;
  const auto t_begin = clock::now();
  std::FILE* pipe = ::popen(cmd.c_str(), "r");
  if (pipe == nullptr) throw std::runtime_error("cannot start: " + cmd);
  std::vector<std::string> tail;
  std::uint64_t last_step = 0;  // of the last thermo line
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), pipe) != nullptr) {
    std::string line(buf.data());
    if (!line.empty() && line.back() == '\n') line.pop_back();
    tail.push_back(line);
    if (tail.size() > 12) tail.erase(tail.begin());
    // thermo: step atoms v_mout ke c_rke
    std::istringstream ls(line);
    std::string first;
    double atoms = 0, mout = 0, ke = 0, rke = 0;
    if ((ls >> first) && !first.empty() &&
        first.find_first_not_of("0123456789") == std::string::npos &&
        (ls >> atoms >> mout >> ke >> rke)) {
      last_step = std::stoull(first);
      if (progress)
        progress(static_cast<double>(last_step) * p.dt, mout, static_cast<std::size_t>(atoms));
    }
  }
  const int status = ::pclose(pipe);
  const double wall = std::chrono::duration<double>(clock::now() - t_begin).count();
  if (status != 0) {
    std::string last;
    std::ifstream log(dir / "liggghts.log");
    for (std::string l; std::getline(log, l);) {
      if (l.rfind("ERROR", 0) == 0) {  // LIGGGHTS' own message first
        last += "\n  " + l;
        break;
      }
    }
    for (const std::string& l : tail) last += "\n  " + l;
    throw std::runtime_error("LIGGGHTS failed (" + cmd + ", status " +
                             std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : status) +
                             ")" + (temporary ? "" : "; its files are in " + dir.string()) + ":" +
                             last);
  }

  const Dump open = read_dump(dir / "open.dump");
  Dump last;  // no final.dump: every grain left (the deck skips it then)
  last.step = last_step;
  if (fs::exists(dir / "final.dump")) last = read_dump(dir / "final.dump");
  CaseResult r;
  r.engine = "liggghts";
  r.ranks = static_cast<int>(c.ranks);
  r.particles = open.grains.size();
  r.porosity = bed_porosity(p.sc, open.grains, c.diameter_m);
  r.bulk_density_kg_m3 = c.density_kg_m3 * (1.0 - r.porosity);
  double m0 = 0.0;
  for (const Grain& g : open.grains)
    m0 += c.density_kg_m3 * std::numbers::pi / 6.0 * g.d * g.d * g.d;
  r.mass_initial_kg = m0;
  if (!c.out_dir.empty()) write_bed_csv(c.out_dir + "/bed.csv", open.grains);

  // discharge.txt: "t_s mass_in_box_kg" every rec_every steps; a point where the mass fell.
  {
    std::ifstream f(dir / "discharge.txt");
    std::string line;
    double prev = 0.0;
    const double noise = 0.25 * c.density_kg_m3 * std::numbers::pi / 6.0 * d_min_m(c) * d_min_m(c) *
                         d_min_m(c);  // as the deck's mass_noise
    while (std::getline(f, line)) {
      if (line.empty() || line[0] == '#') continue;
      std::istringstream ls(line);
      double t = 0, m_box = 0, m_in = 0, n_in = 0;
      if (!(ls >> t >> m_box >> m_in >> n_in)) continue;
      if (t > c.t_max_s) break;
      r.reinserted = static_cast<std::uint64_t>(std::llround(n_in));
      const double out = m0 + m_in - m_box;
      if (out - prev > noise) {
        r.discharge.emplace_back(t, out);
        prev = out;
      }
    }
  }
  r.mass_discharged_kg = r.discharge.empty() ? 0.0 : r.discharge.back().second;
  r.head_m = c.head_m;
  const double t_end = static_cast<double>(last.step - open.step) * p.dt;
  const double t_last = r.discharge.empty() ? 0.0 : r.discharge.back().first;
  if (last.grains.empty()) {
    r.stop_reason = StopReason::empty;
  } else if (t_end >= c.t_max_s) {
    r.stop_reason = StopReason::t_max;
  } else {  // no discharge for jam_window_s: jammed if grains are still above the outlet
    std::size_t over = 0;
    for (const Grain& g : last.grains) {
      const bool in_x = g.x > p.sc.outlet_x0 - p.d_max && g.x < p.sc.outlet_x1 + p.d_max;
      const bool in_y =
          p.sc.outlet_all_y || (g.y > p.sc.outlet_y0 - p.d_max && g.y < p.sc.outlet_y1 + p.d_max);
      over += in_x && in_y ? 1U : 0U;
    }
    r.stop_reason = over == 0 ? StopReason::empty : StopReason::jammed;
  }
  r.jammed = r.stop_reason == StopReason::jammed;
  if (r.stop_reason == StopReason::empty) r.t_empty_s = t_last;
  fit_discharge(c, p.sc, norm(p.gravity.at(0.0)), true, r.particles, m0, r);
  r.settle_time_s = static_cast<double>(open.step) * p.dt;
  r.worst_overlap_rel = std::numeric_limits<double>::quiet_NaN();  // LIGGGHTS reports none
  r.dt_s = p.dt;
  r.t_contact_s = p.lim.t_contact_s;
  r.steps = last.step;
  r.wall_s = wall;
  r.threads = 1;
  r.contact_kernel = "liggghts " + contact_args(c);
  r.pull_off_n = pull_off_mean_n(c);
  r.bond_number = bond_number(c, norm(p.gravity.at(0.0)));
  r.coarse_graining_note = coarse_note(c);
  r.engine_deck = in.text("in.case");
  r.engine_log = read_text(dir / "liggghts.log");
  // "Loop time of T on P procs for S steps with A atoms": the particle-steps. (The runs print
  // no neighbour-list statistics, `post no`: neighbor_rebuilds stays 0 for this engine.)
  double particle_steps = 0.0;
  std::istringstream log(r.engine_log);
  std::string line;
  while (std::getline(log, line)) {
    double t = 0, procs = 0, steps = 0, atoms = 0;
    if (std::sscanf(line.c_str(), "Loop time of %lf on %lf procs for %lf steps with %lf atoms", &t,
                    &procs, &steps, &atoms) == 4) {
      particle_steps += steps * atoms;
    }
  }
  r.particle_steps_per_s = wall > 0.0 ? particle_steps / wall : 0.0;
  return r;
}

}  // namespace dosekit::dem
