// run_case: fill -> settle (gate shut) -> open -> discharge -> fit; checkpoints and outputs.
#include "dosekit/dem/case/run.hpp"

#include "dosekit/dem/engine/contact/contact_batch.hpp"
#include "dosekit/dem/engine/contact/pull_off.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <type_traits>

#include "dosekit/dem/case/config_fields.hpp"
#include "dosekit/dem/case/io.hpp"
#include "dosekit/dem/case/liggghts_backend.hpp"
#include "dosekit/dem/case/scenario/hopper.hpp"
#include "dosekit/dem/case/steady_fit.hpp"
#include "dosekit/dem/engine/system.hpp"
#include "dosekit/flight/beverloo.hpp"

#ifndef DOSEKIT_VERSION_STRING
#define DOSEKIT_VERSION_STRING "unknown"
#endif

namespace dosekit::dem {

const char* code_version() {
  return DOSEKIT_VERSION_STRING;
}

const char* to_string(StopReason reason) {
  switch (reason) {
    case StopReason::empty:
      return "empty";
    case StopReason::jammed:
      return "jammed";
    case StopReason::t_max:
      return "t_max";
    case StopReason::killed:
      return "killed";
    case StopReason::steady:
      return "steady";
  }
  return "unknown";
}

namespace {

constexpr std::uint64_t kSettleCheckEvery = 200;  // steps between kinetic-energy checks
constexpr char kMagic[16] = "DOSEKIT-DEM-CK2";
constexpr char kMagicOld[16] = "DOSEKIT-DEM-CK1";  // before the constant head and the packing
constexpr double kSteadyCheckEvery_s = 0.05;       // head runs: steady-stop test period

// The phase of a run; stored in checkpoints as its 4-byte value.
enum class RunPhase : std::int32_t {
  settling = 0,     ///< gate shut, waiting for the bed to come to rest
  discharging = 1,  ///< gate open, counting the grains that leave
};

struct RunState {
  RunPhase phase = RunPhase::settling;
  double t_open = 0.0;
  double mass_out = 0.0;
  double last_discharge_t = 0.0;
  double settle_time = 0.0;
  double settle_min_t = 0.0;
  double porosity = 0.0;
  double mass_initial = 0.0;
  double particle_steps = 0.0;
  double wall_prev = 0.0;  // wall time of earlier (killed) legs of this run
  double next_progress_t = 0.0;
  std::uint64_t particles_settled = 0;
  std::uint64_t escaped = 0;
  std::uint64_t n_active = 0;
  std::vector<std::pair<double, double>> discharge;
  // Packing::dense: 0 while the bed settles with fill_friction, 1 once the friction is back.
  std::int32_t settle_stage = 0;
  // Constant head (CaseConfig::head_m): the re-insertion layer and what waits for it.
  double z_insert = 0.0;        ///< centre height of the re-insertion layer (m)
  double insert_every_s = 0.0;  ///< time for a grain released at rest to fall d_max (s)
  double next_insert_t = 0.0;
  double next_steady_t = 0.0;    ///< next steady-stop test (s after opening)
  double mass_in = 0.0;          ///< mass put back (kg)
  std::uint64_t grains_out = 0;  ///< grains that left through the outlet
  std::uint64_t reinserted = 0;
  std::uint64_t insert_batches = 0;
  std::uint64_t pending_max = 0;  ///< most grains ever waiting for a free spot
  std::vector<double> pending_r;  ///< radii of the grains that left and wait to be put back
};

struct Engine {
  CaseConfig cfg;
  Scenario sc;
  System sys;
  RunState st;
  StepLimits lim{};
  double d_mean = 0.0, d_max = 0.0;
};

}  // namespace

double mean_grain_mass_kg(const CaseConfig& c) {
  return c.density_kg_m3 * std::numbers::pi / 6.0 * c.diameter_m * c.diameter_m * c.diameter_m;
}

ContactModel case_contact_law(const CaseConfig& c, double mu) {
  ContactModel m;
  m.hertz = c.contact == ContactLaw::hertz;
  const double beta = damping_ratio_from_restitution(c.restitution);
  m.linear = NormalLinear{c.stiffness_n_m, c.stiffness_n_m * c.tangential_stiffness_ratio, beta};
  m.hertz_model.young_eff = c.young_pa / (2.0 * (1.0 - c.poisson * c.poisson));
  m.hertz_model.shear_eff = c.young_pa / (4.0 * (2.0 - c.poisson) * (1.0 + c.poisson));
  m.hertz_model.beta = beta;
  m.tangential.mu = mu;
  m.rolling.mu_r = c.rolling_friction;
  switch (c.cohesion_model) {
    case CohesionModel::none:
      m.cohesion.law = CohesionLaw::none;
      break;
    case CohesionModel::sjkr:
      m.cohesion.law = CohesionLaw::sjkr;
      break;
    case CohesionModel::vdw:
      m.cohesion.law = CohesionLaw::vdw;
      break;
  }
  m.cohesion.energy_density_j_m3 = c.cohesion_energy_density_j_m3;
  m.cohesion.hamaker_j = c.hamaker_j;
  m.cohesion.cutoff_m = c.vdw_cutoff_m;
  m.cohesion.min_separation_m = c.vdw_min_separation_m;
  if (c.bond_lunar > 0.0) {  // the strength for F_pull(mean, mean) = Bo m g_moon
    const double r = 0.5 * c.diameter_m;
    set_cohesion_for_pull_off(m, r, r, c.bond_lunar * mean_grain_mass_kg(c) * kLunarG_m_s2);
  }
  return m;
}

double pull_off_mean_n(const CaseConfig& c) {
  return pull_off(case_contact_law(c, c.friction), 0.5 * c.diameter_m, 0.5 * c.diameter_m).force_n;
}

double bond_number(const CaseConfig& c, double g_m_s2) {
  if (c.cohesion_model == CohesionModel::none) return std::numeric_limits<double>::quiet_NaN();
  return pull_off_mean_n(c) / (mean_grain_mass_kg(c) * g_m_s2);
}

namespace {

void set_gate(Engine& e, bool open) {
  Wall& g = e.sys.walls[e.sc.gate];
  if (e.sc.gate_is_hole)
    g.hole_open = open;
  else
    g.enabled = !open;
}

// The contact laws of the settling or the discharge: Packing::dense settles with
// mu = fill_friction and mu_r = 0.
void set_laws(Engine& e, bool filling) {
  const CaseConfig& c = e.cfg;
  e.sys.prm.pair = case_contact_law(c, filling ? c.fill_friction : c.friction);
  e.sys.prm.wall = case_contact_law(c, filling ? c.fill_friction : c.wall_friction);
  if (filling) e.sys.prm.pair.rolling.mu_r = e.sys.prm.wall.rolling.mu_r = 0.0;
}

// Everything but the grains: scenario, laws, step, gravity.
void prepare(Engine& e) {
  const CaseConfig& c = e.cfg;
  validate(c);
  e.lim = step_limits(c);
  e.d_mean = c.diameter_m;
  const double d_min = 2.0 * c.diameter_m / (1.0 + c.size_ratio);
  e.d_max = c.size_ratio * d_min;
  e.sc = build_scenario(c, e.d_max);
  e.sys.walls = e.sc.walls;
  set_laws(e, c.packing == Packing::dense);
  e.sys.prm.dt_s = c.dt_s > 0.0 ? c.dt_s : e.lim.dt_auto_s;
  e.sys.prm.skin_m = c.skin_rel * c.diameter_m;
  e.sys.prm.periodic = e.sc.periodic;
  e.sys.prm.threads = static_cast<int>(c.threads);
  if (!c.g_profile_csv.empty()) {
    e.sys.gravity = GravityProfile::from_csv(c.g_profile_csv);
  } else {
    e.sys.gravity = GravityProfile::constant({0.0, 0.0, -c.g_m_s2});
  }
  if (e.sys.gravity.max_magnitude() <= 0.0)
    throw ConfigError("g_profile_csv", "gravity is zero everywhere");
}

void fill(Engine& e) {
  const CaseConfig& c = e.cfg;
  std::vector<Grain> bed;
  if (!c.init_bed_csv.empty()) {
    bed = read_bed_csv(c.init_bed_csv);
  } else {
    SizeSampler sizes(c.diameter_m, c.diameter_sd_rel, c.size_ratio, c.seed);
    const std::int64_t count = c.particles > 0 ? c.particles : head_fill_grains(c);
    bed = insert_grains(e.sc, static_cast<std::size_t>(count), sizes);
  }
  double z_top = 0.0;
  for (const auto& g : bed) {
    e.sys.p.add(g.x, g.y, g.z, 0.5 * g.d, c.density_kg_m3);
    z_top = std::max(z_top, g.z);
  }
  if (c.head_m > 0.0 && !c.init_bed_csv.empty() && z_top + 0.5 * e.d_mean < c.head_m) {
    throw ConfigError("head_m", "the bed in '" + c.init_bed_csv + "' reaches " +
                                    format_brief(z_top + 0.5 * e.d_mean) +
                                    " m, below the head of " + format_brief(c.head_m) + " m");
  }
  e.sc.bounds.hi.z = z_top + 4.0 * e.d_max;
  e.sys.prm.bounds = e.sc.bounds;
  const double g0 = norm(e.sys.gravity.at(0.0));
  // An inserted lattice must at least have had time to fall; a given bed is already down.
  e.st.settle_min_t =
      c.init_bed_csv.empty() && g0 > 0.0 ? std::sqrt(2.0 * std::max(z_top, e.d_max) / g0) : 0.0;
  e.st.n_active = e.sys.p.size();
  set_gate(e, false);
  e.sys.setup();
}

std::vector<Grain> snapshot(const Particles& p) {
  std::vector<Grain> bed;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.active[i]) bed.push_back({p.x[i], p.y[i], p.z[i], 2.0 * p.r[i]});
  }
  return bed;
}

// ---- checkpoint (binary, every piece of state, so that a resumed run is bit-identical) ----
struct Writer {
  std::ostream& f;
  template <class T>
  void pod(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    f.write(reinterpret_cast<const char*>(&v), sizeof v);
  }
  template <class T>
  void vec(const std::vector<T>& v) {
    pod(static_cast<std::uint64_t>(v.size()));
    if (!v.empty())
      f.write(reinterpret_cast<const char*>(v.data()),
              static_cast<std::streamsize>(v.size() * sizeof(T)));
  }
  void str(const std::string& s) { vec(std::vector<char>(s.begin(), s.end())); }
  // The contact history as one array of ContactHistory (spring, rolling torque) per pair: the
  // format from before the list kept the two apart.
  void history(const NeighborList& nl) {
    std::vector<ContactHistory> h(nl.xi.size());
    for (std::size_t k = 0; k < h.size(); ++k) h[k] = nl.history(k);
    vec(h);
  }
};
struct Reader {
  std::istream& f;
  std::string path;
  template <class T>
  void pod(T& v) {
    f.read(reinterpret_cast<char*>(&v), sizeof v);
    if (!f) throw std::runtime_error(path + ": truncated checkpoint");
  }
  template <class T>
  void vec(std::vector<T>& v) {
    std::uint64_t n = 0;
    pod(n);
    if (n > (1ULL << 34)) throw std::runtime_error(path + ": corrupt checkpoint");
    v.resize(n);
    if (n != 0)
      f.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
    if (!f) throw std::runtime_error(path + ": truncated checkpoint");
  }
  std::string str() {
    std::vector<char> v;
    vec(v);
    return {v.begin(), v.end()};
  }
  void history(NeighborList& nl) {
    std::vector<ContactHistory> h;
    vec(h);
    nl.xi.resize(h.size());
    nl.m_roll.resize(h.size());
    for (std::size_t k = 0; k < h.size(); ++k) nl.set_history(k, h[k]);
  }
};

// P, NL: Particles / NeighborList, const when writing.
template <class IO, class P>
void particles_io(IO& io, P& p) {
  for (auto* v : {&p.x, &p.y, &p.z, &p.vx, &p.vy, &p.vz, &p.wx, &p.wy, &p.wz, &p.fx, &p.fy, &p.fz,
                  &p.tx, &p.ty, &p.tz, &p.r, &p.m, &p.inv_m, &p.inv_i}) {
    io.vec(*v);
  }
  io.vec(p.id);
  io.vec(p.active);
  io.vec(p.walls);
}
template <class IO, class NL>
void list_io(IO& io, NL& nl) {
  io.vec(nl.start);
  io.vec(nl.partner);
  io.history(nl);
  io.vec(nl.rstart);
  io.vec(nl.rpair);
  io.vec(nl.wstart);
  io.vec(nl.wlist);
  io.vec(nl.x0);
  io.vec(nl.y0);
  io.vec(nl.z0);
  io.vec(nl.touching);
}
}  // namespace

void write_grains_state(std::ostream& out, const System& s) {
  Writer w{out};
  particles_io(w, s.p);
  list_io(w, s.nl);
}

void read_grains_state(std::istream& in, const std::string& what, System& s) {
  Reader r{in, what};
  particles_io(r, s.p);
  list_io(r, s.nl);
  s.nl.prepare_scratch(s.p, std::max(1, s.prm.threads));
  s.p.next_id = 0;
  for (const std::uint32_t i : s.p.id) s.p.next_id = std::max(s.p.next_id, i + 1);
}

namespace {

template <class IO>
void scalars_io(IO& io, Engine& e) {
  System& s = e.sys;
  io.pod(s.t_s);
  io.pod(s.steps);
  io.pod(s.rebuilds);
  io.pod(s.worst_overlap_rel);
  io.pod(s.gravity_t0_s);
  io.pod(s.prm.bounds);
  RunState& st = e.st;
  io.pod(st.phase);
  io.pod(st.t_open);
  io.pod(st.mass_out);
  io.pod(st.last_discharge_t);
  io.pod(st.settle_time);
  io.pod(st.settle_min_t);
  io.pod(st.porosity);
  io.pod(st.mass_initial);
  io.pod(st.particle_steps);
  io.pod(st.wall_prev);
  io.pod(st.next_progress_t);
  io.pod(st.particles_settled);
  io.pod(st.escaped);
  io.pod(st.n_active);
  io.vec(st.discharge);
  io.pod(st.settle_stage);
  io.pod(st.z_insert);
  io.pod(st.insert_every_s);
  io.pod(st.next_insert_t);
  io.pod(st.next_steady_t);
  io.pod(st.mass_in);
  io.pod(st.grains_out);
  io.pod(st.reinserted);
  io.pod(st.insert_batches);
  io.pod(st.pending_max);
  io.vec(st.pending_r);
  std::vector<std::uint8_t> flags;
  for (const auto& w : s.walls)
    flags.push_back(static_cast<std::uint8_t>((w.enabled ? 1 : 0) | (w.hole_open ? 2 : 0)));
  io.vec(flags);
  for (std::size_t k = 0; k < s.walls.size() && k < flags.size(); ++k) {
    s.walls[k].enabled = (flags[k] & 1) != 0;
    s.walls[k].hole_open = (flags[k] & 2) != 0;
  }
}

void write_checkpoint(Engine& e, double wall_now) {
  const std::string dir = e.cfg.out_dir;
  std::filesystem::create_directories(dir);
  const std::string tmp = dir + "/checkpoint.bin.tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    Writer w{out};
    if (!w.f) throw std::runtime_error("cannot write checkpoint in '" + dir + "'");
    w.f.write(kMagic, sizeof kMagic);
    w.str(config_to_text(e.cfg));
    w.vec(e.sys.gravity.times());
    w.vec(e.sys.gravity.values());
    const double saved = e.st.wall_prev;
    e.st.wall_prev = wall_now;
    scalars_io(w, e);
    e.st.wall_prev = saved;
    write_grains_state(out, e.sys);
    if (!w.f) throw std::runtime_error("cannot write checkpoint in '" + dir + "'");
  }
  std::filesystem::rename(tmp, dir + "/checkpoint.bin");
}

void read_checkpoint(const std::string& dir, Engine& e, bool config_only) {
  std::ifstream in(dir + "/checkpoint.bin", std::ios::binary);
  Reader r{in, dir + "/checkpoint.bin"};
  if (!r.f) throw std::runtime_error("no checkpoint in '" + dir + "' (checkpoint.bin)");
  char magic[16];
  r.f.read(magic, sizeof magic);
  if (r.f && std::memcmp(magic, kMagicOld, sizeof magic) == 0)
    throw std::runtime_error(r.path + ": a checkpoint of an older dosekit (format CK1); rerun it");
  if (!r.f || std::memcmp(magic, kMagic, sizeof magic) != 0)
    throw std::runtime_error(r.path + ": not a dosekit DEM checkpoint");
  e.cfg = config_from_text(r.str());
  if (config_only) return;
  std::vector<double> gt;
  std::vector<Vec3> gv;
  r.vec(gt);
  r.vec(gv);
  const std::string profile = e.cfg.g_profile_csv;
  e.cfg.g_profile_csv.clear();  // the stored table is authoritative (the file may be gone)
  prepare(e);
  e.cfg.g_profile_csv = profile;
  e.sys.gravity = GravityProfile::from_table(gt, gv);
  scalars_io(r, e);
  read_grains_state(in, r.path, e.sys);
  // prepare() set the laws of a settling bed; a dense bed past its fill_friction stage has its
  // friction back.
  if (e.st.phase == RunPhase::discharging || e.st.settle_stage == 1) set_laws(e, false);
}

}  // namespace

std::string coarse_note(const CaseConfig& c) {
  std::string s = "grains of mean diameter " + format_double(c.diameter_m) + " m, ";
  if (c.contact == ContactLaw::hertz) {
    s += "Hertz-Mindlin with E = " + format_double(c.young_pa) + " Pa";
  } else {
    s += "linear spring-dashpot kn = " + format_double(c.stiffness_n_m) + " N/m";
    if (c.stiffness_n_m < 1e8)
      s += " (reduced from Table 1's 1e8 N/m to allow a practical step; flow rate is insensitive "
           "to kn)";
    else
      s += " (Table 1 stiffness)";
  }
  s += "; the paper's grains are ~100 um, so these grains are coarse-grained (upscaled) for a "
       "tractable count";
  return s;
}

namespace {
// The first time the bed left in the hopper is less than 2 D deep: its mass falls below the
// hopper's volume up to 2 D at the settled bulk density (+inf if it never does).
double time_bed_below_two_orifices(const CaseConfig& c, const Scenario& sc,
                                   const std::vector<std::pair<double, double>>& discharge,
                                   double mass_initial, double bulk_density_kg_m3) {
  const double mass_2d = hopper_volume(sc, 0.0, 2.0 * c.orifice_m) * bulk_density_kg_m3;
  for (const auto& [t, m] : discharge) {
    if (mass_initial - m < mass_2d) return t;
  }
  return mass_initial < mass_2d ? 0.0 : std::numeric_limits<double>::infinity();
}

// ---- constant head (CaseConfig::head_m) ----
// A 64-bit mix of (seed, batch, k): the re-insertion's site order, the same on any thread
// count and after a resume (no generator state to carry).
std::uint64_t mix(std::uint64_t a, std::uint64_t b, std::uint64_t c) {
  std::uint64_t z = a * 0x9E3779B97F4A7C15ULL ^ (b + 0xBF58476D1CE4E5B9ULL) * 0x94D049BB133111EBULL;
  z ^= c + 0x2545F4914F6CDD1DULL + (z << 6) + (z >> 2);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

// At the gate's opening: the layer the grains that leave are put back into, one d_max above
// the settled bed's highest grain and at least head_m, and the domain's top above it.
void start_head(Engine& e) {
  const Particles& p = e.sys.p;
  double z_top = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.active[i]) z_top = std::max(z_top, p.z[i] + p.r[i]);
  }
  RunState& st = e.st;
  st.z_insert = std::max(z_top, e.cfg.head_m) + e.d_max;
  // The live bounds (a resumed run's come from its checkpoint, not from the scenario).
  e.sys.prm.bounds.hi.z = std::max(e.sys.prm.bounds.hi.z, st.z_insert + 4.0 * e.d_max);
  e.sc.bounds = e.sys.prm.bounds;
  const double g = norm(e.sys.gravity.at(0.0));
  st.insert_every_s = std::sqrt(2.0 * e.d_max / g);
  st.next_insert_t = e.sys.t_s;
}

// Puts waiting grains back, at rest, at free sites of the re-insertion layer: a lattice of
// 1.1 d_max over the fill footprint (insert_grains' spacing, clear of the walls), visited in a
// seeded order; a site is free when no grain near the layer overlaps a sphere of d_max there.
// Grains that find no site wait for the next batch. Adds grains, so the lists are rebuilt.
void put_back(Engine& e) {
  RunState& st = e.st;
  Particles& p = e.sys.p;
  const Scenario& sc = e.sc;
  const double s = 1.1 * e.d_max;
  const auto nx = static_cast<std::size_t>(std::floor((sc.fill_x1 - sc.fill_x0) / s));
  const auto ny = static_cast<std::size_t>(std::floor((sc.fill_y1 - sc.fill_y0) / s));
  const double sx = (sc.fill_x1 - sc.fill_x0) / static_cast<double>(nx);
  const double sy = (sc.fill_y1 - sc.fill_y0) / static_cast<double>(ny);
  // Grains that could touch a new one: centres within r_max + d_max/2 of the layer.
  const double reach = e.d_max;
  std::vector<std::array<double, 4>> near;  // x, y, z, r
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.active[i] && std::abs(p.z[i] - st.z_insert) < reach)
      near.push_back({p.x[i], p.y[i], p.z[i], p.r[i]});
  }
  std::vector<std::pair<std::uint64_t, std::size_t>> order(nx * ny);
  for (std::size_t k = 0; k < order.size(); ++k)
    order[k] = {mix(e.cfg.seed, st.insert_batches, k), k};
  std::sort(order.begin(), order.end());
  ++st.insert_batches;
  std::size_t placed = 0;
  const double r_new = 0.5 * e.d_max;  // a site is sized for the largest grain
  for (const auto& [key, k] : order) {
    if (placed == st.pending_r.size()) break;
    const double x = sc.fill_x0 + (static_cast<double>(k % nx) + 0.5) * sx;
    const double y = sc.fill_y0 + (static_cast<double>(k / nx) + 0.5) * sy;
    bool free = true;
    for (const auto& q : near) {
      const double dx = q[0] - x, dy = q[1] - y, dz = q[2] - st.z_insert, rr = q[3] + r_new;
      if (dx * dx + dy * dy + dz * dz < rr * rr) {
        free = false;
        break;
      }
    }
    if (!free) continue;
    const double r = st.pending_r[placed++];
    p.add(x, y, st.z_insert, r, e.cfg.density_kg_m3);
    near.push_back({x, y, st.z_insert, r_new});
    st.mass_in += p.m.back();
  }
  if (placed == 0) return;
  st.pending_r.erase(st.pending_r.begin(), st.pending_r.begin() + static_cast<long>(placed));
  st.reinserted += placed;
  st.n_active += placed;
  e.sys.rebuild();
}

// What find_steady_window looks at for a case: after 5 sqrt(D/g) at the opening; for a draining
// bed until it is less than 2 D deep; under a constant head of at least 2 D to the end (the bed
// holds its depth), and with a lower head nowhere.
SteadyOptions steady_options(const CaseConfig& c, const Scenario& sc, double g_open_m_s2,
                             const std::vector<std::pair<double, double>>& discharge,
                             std::size_t particles_settled, double mass_initial_kg,
                             double bulk_density_kg_m3) {
  SteadyOptions o;
  o.t_from_s = 5.0 * std::sqrt(c.orifice_m / g_open_m_s2);
  if (c.head_m > 0.0) {
    if (c.head_m < 2.0 * c.orifice_m) o.t_to_s = 0.0;
  } else {
    o.t_to_s = time_bed_below_two_orifices(c, sc, discharge, mass_initial_kg, bulk_density_kg_m3);
  }
  o.grain_mass_kg = mass_initial_kg / static_cast<double>(particles_settled);
  return o;
}
}  // namespace

void fit_discharge(const CaseConfig& c, const Scenario& sc, double g_open_m_s2, bool opened,
                   std::size_t particles_settled, double mass_initial_kg, CaseResult& r) {
  if (const auto fit = steady_rate_fit(r.discharge, c.fit_lo, c.fit_hi)) {
    r.mass_rate_kg_s = fit->slope;
    r.mass_rate_ci95_kg_s = fit->slope_ci95;
    r.fit_t0_s = fit->t0;
    r.fit_t1_s = fit->t1;
    r.fit_points = fit->n;
  } else {
    r.mass_rate_ci95_kg_s = std::numeric_limits<double>::quiet_NaN();
  }
  // The steady window of the discharge, its rate as the run's rate, and Beverloo's C of it.
  if (!opened || particles_settled == 0) {
    r.steady_reason = "the gate never opened";
    return;
  }
  const double g = g_open_m_s2;
  SteadySearch found =
      find_steady_window(r.discharge, steady_options(c, sc, g, r.discharge, particles_settled,
                                                     mass_initial_kg, r.bulk_density_kg_m3));
  if (c.head_m > 0.0 && c.head_m < 2.0 * c.orifice_m && !found.window)
    found.reason = "the head is less than 2 D above the outlet";
  r.steady_reason = found.reason;
  r.steady = found.window;
  if (!r.steady) return;
  r.mass_rate_kg_s = r.steady->mass_rate_kg_s;
  r.mass_rate_ci95_kg_s = r.steady->mass_rate_ci95_kg_s;
  r.mass_rate_steady = true;
  flight::BeverlooParams<double> p;
  p.g_m_s2 = g;
  p.D_m = c.orifice_m;
  p.d_m = c.diameter_m;
  p.C = 1.0;
  p.k = 1.5;
  p.shape = c.scenario == "slot" ? flight::OrificeShape::slot : flight::OrificeShape::square;
  p.length_m = c.slot_thickness_m;
  const flight::Result<double> w1 = flight::beverloo_mass_rate(p, {r.bulk_density_kg_m3, 0.0});
  if (w1) r.beverloo_C = r.mass_rate_kg_s / *w1;
}

namespace {

CaseResult drive(Engine& e, const ProgressFn& progress) {
  using clock = std::chrono::steady_clock;
  const auto t_begin = clock::now();
  auto wall_now = [&] {
    return e.st.wall_prev + std::chrono::duration<double>(clock::now() - t_begin).count();
  };
  const CaseConfig& c = e.cfg;
  System& s = e.sys;
  RunState& st = e.st;
  const auto ck_every = static_cast<std::uint64_t>(c.checkpoint_every);
  const auto vtk_every = static_cast<std::uint64_t>(c.vtk_every);
  const auto kill = static_cast<std::uint64_t>(c.kill_after_steps);
  if (vtk_every > 0) std::filesystem::create_directories(c.out_dir + "/vtk");
  StopReason stop = StopReason::t_max;
  bool done = false;
  s.prm.exit_z_m = e.sc.z_remove;  // the outlet, for s.exits() once the gate is open
  while (!done) {
    if (kill > 0 && s.steps >= kill) {
      stop = StopReason::killed;
      break;
    }
    s.prm.watch_exits =
        st.phase == RunPhase::discharging;  // the step lists the grains that left (s.exits())
    s.step();
    st.particle_steps += static_cast<double>(st.n_active);
    if (st.phase == RunPhase::settling) {
      if (s.steps % kSettleCheckEvery == 0) {
        const double g0 = norm(s.gravity.at(0.0));
        double mass = 0.0;
        for (std::size_t i = 0; i < s.p.size(); ++i) mass += s.p.m[i];
        const double scale = mass * g0 * e.d_mean;
        const bool calm = s.kinetic_energy() < c.settle_ke_rel * scale && s.t_s >= st.settle_min_t;
        if ((calm || s.t_s >= c.settle_t_max_s) && c.packing == Packing::dense &&
            st.settle_stage == 0) {
          // The dense bed is down: friction back, and one more check of calm (the bed stays
          // put: more friction adds no force to a static packing).
          set_laws(e, false);
          st.settle_stage = 1;
          st.settle_min_t = s.t_s + static_cast<double>(kSettleCheckEvery) * s.prm.dt_s;
        } else if (calm || (s.t_s >= c.settle_t_max_s &&
                            (st.settle_stage == 0 || s.t_s >= st.settle_min_t))) {
          const std::vector<Grain> bed = snapshot(s.p);
          st.porosity = bed_porosity(e.sc, bed, e.d_mean);
          st.mass_initial = mass;
          st.particles_settled = bed.size();
          st.settle_time = s.t_s;
          if (!c.out_dir.empty()) {
            std::filesystem::create_directories(c.out_dir);
            write_bed_csv(c.out_dir + "/bed.csv", bed);
          }
          set_gate(e, true);
          if (c.head_m > 0.0) start_head(e);
          s.rebuild();
          st.t_open = s.t_s;
          st.last_discharge_t = s.t_s;
          st.next_progress_t = s.t_s;
          s.gravity_t0_s = s.t_s;
          st.phase = RunPhase::discharging;
        }
      }
    } else {
      bool any = false;
      for (const std::uint32_t i : s.exits()) {      // through the outlet, or out of the box
        const bool left = s.p.z[i] < e.sc.z_remove;  // (the step deactivated it)
        --st.n_active;
        if (left) {
          st.mass_out += s.p.m[i];
          ++st.grains_out;
          any = true;
          if (c.head_m > 0.0) st.pending_r.push_back(s.p.r[i]);
        } else {
          ++st.escaped;
        }
      }
      if (any) {
        st.discharge.emplace_back(s.t_s - st.t_open, st.mass_out);
        st.last_discharge_t = s.t_s;
      }
      st.pending_max = std::max<std::uint64_t>(st.pending_max, st.pending_r.size());
      if (!st.pending_r.empty() && s.t_s >= st.next_insert_t) {
        put_back(e);
        st.next_insert_t = s.t_s + st.insert_every_s;
      }
      if (c.head_m > 0.0 && c.steady_ci_rel > 0.0 && s.t_s - st.t_open >= st.next_steady_t) {
        st.next_steady_t = s.t_s - st.t_open + kSteadyCheckEvery_s;
        const double bulk = c.density_kg_m3 * (1.0 - st.porosity);
        const SteadySearch found = find_steady_window(
            st.discharge,
            steady_options(c, e.sc, norm(s.gravity.at(0.0)), st.discharge,
                           static_cast<std::size_t>(st.particles_settled), st.mass_initial, bulk));
        if (found.window &&
            found.window->mass_rate_ci95_kg_s <= c.steady_ci_rel * found.window->mass_rate_kg_s) {
          stop = StopReason::steady;
          done = true;
        }
      }
      if (done) {
        // the steady window is reached
      } else if (st.n_active == 0) {
        stop = StopReason::empty;
        done = true;
      } else if (s.t_s - st.last_discharge_t > c.jam_window_s) {
        std::size_t over = 0;  // grains still above the outlet footprint
        for (std::size_t i = 0; i < s.p.size(); ++i) {
          if (!s.p.active[i]) continue;
          const bool in_x =
              s.p.x[i] > e.sc.outlet_x0 - e.d_max && s.p.x[i] < e.sc.outlet_x1 + e.d_max;
          const bool in_y = e.sc.outlet_all_y || (s.p.y[i] > e.sc.outlet_y0 - e.d_max &&
                                                  s.p.y[i] < e.sc.outlet_y1 + e.d_max);
          over += in_x && in_y ? 1U : 0U;
        }
        stop = over == 0 ? StopReason::empty : StopReason::jammed;
        done = true;
      } else if (s.t_s - st.t_open >= c.t_max_s) {
        stop = StopReason::t_max;
        done = true;
      }
    }
    if (vtk_every > 0 && s.steps % vtk_every == 0) {
      char name[64];
      std::snprintf(name, sizeof name, "/vtk/grains_%010llu.vtk",
                    static_cast<unsigned long long>(s.steps));
      write_vtk(c.out_dir + name, s.p);
    }
    if (progress && s.t_s >= st.next_progress_t) {
      st.next_progress_t = s.t_s + 0.01;
      progress(s.t_s, st.mass_out, static_cast<std::size_t>(st.n_active));
    }
    if (ck_every > 0 && s.steps % ck_every == 0 && !done) write_checkpoint(e, wall_now());
  }

  CaseResult r;
  // Grains in the settled bed (or, if stopped while settling, those present now).
  r.particles = static_cast<std::size_t>(st.phase == RunPhase::discharging ? st.particles_settled
                                                                           : st.n_active);
  r.porosity = st.porosity;
  r.bulk_density_kg_m3 = c.density_kg_m3 * (1.0 - st.porosity);
  r.discharge = st.discharge;
  fit_discharge(c, e.sc, norm(e.sys.gravity.at(0.0)), st.phase == RunPhase::discharging,
                static_cast<std::size_t>(st.particles_settled), st.mass_initial, r);
  r.stop_reason = stop;
  r.jammed = stop == StopReason::jammed;
  if (stop == StopReason::empty) r.t_empty_s = st.last_discharge_t - st.t_open;
  r.mass_initial_kg = st.mass_initial;
  r.mass_discharged_kg = st.mass_out;
  r.settle_time_s = st.settle_time;
  r.worst_overlap_rel = s.worst_overlap_rel;
  r.dt_s = s.prm.dt_s;
  r.t_contact_s = e.lim.t_contact_s;
  r.steps = s.steps;
  r.neighbor_rebuilds = s.rebuilds;
  r.wall_s = wall_now();
  r.particle_steps_per_s = r.wall_s > 0.0 ? st.particle_steps / r.wall_s : 0.0;
  r.threads = s.prm.threads;
  r.engine = "native";
  r.ranks = 1;
  r.contact_kernel = batch_kernel_name(batch_kernel_for(s.prm.pair));
  r.pull_off_n = pull_off_mean_n(c);
  r.bond_number = bond_number(c, norm(s.gravity.at(0.0)));
  r.head_m = c.head_m;
  r.grains_discharged = st.grains_out;
  r.reinserted = st.reinserted;
  r.reinsert_pending_max = st.pending_max;
  r.packing = c.packing;
  r.coarse_graining_note = coarse_note(c);
  return r;
}

}  // namespace

CaseResult run_case(const CaseConfig& cfg, const ProgressFn& progress) {
  if (cfg.engine == "liggghts") return run_liggghts_case(cfg, progress);
  if ((cfg.checkpoint_every > 0 || cfg.vtk_every > 0) && cfg.out_dir.empty()) {
    throw ConfigError(cfg.checkpoint_every > 0 ? "checkpoint_every" : "vtk_every",
                      "checkpoints and VTK frames need an output directory (out_dir)");
  }
  Engine e;
  e.cfg = cfg;
  prepare(e);
  fill(e);
  return drive(e, progress);
}

CaseConfig checkpoint_config(const std::string& dir) {
  Engine e;
  read_checkpoint(dir, e, true);
  return e.cfg;
}

CaseResult resume_case(const std::string& dir, const ProgressFn& progress,
                       std::int64_t kill_after_steps, std::int64_t threads) {
  Engine e;
  read_checkpoint(dir, e, false);
  e.cfg.out_dir = dir;
  e.cfg.kill_after_steps = kill_after_steps;
  if (threads > 0) {
    e.cfg.threads = threads;
    e.sys.prm.threads = static_cast<int>(threads);
  }
  return drive(e, progress);
}

std::string result_to_json(const CaseResult& r) {
  auto num = [](double v) { return std::isfinite(v) ? format_double(v) : std::string("null"); };
  std::string o = "{";
  o += "\"particles\":" + std::to_string(r.particles);
  o += ",\"porosity\":" + num(r.porosity);
  o += ",\"bulk_density_kg_m3\":" + num(r.bulk_density_kg_m3);
  o += ",\"mass_rate_kg_s\":" + num(r.mass_rate_kg_s);
  o += ",\"mass_rate_ci95_kg_s\":" + num(r.mass_rate_ci95_kg_s);
  o += std::string(",\"mass_rate_steady\":") + (r.mass_rate_steady ? "true" : "false");
  if (r.steady) {
    const SteadyWindow& w = *r.steady;
    o += ",\"steady\":{\"t_start_s\":" + num(w.t_start_s) + ",\"t_end_s\":" + num(w.t_end_s) +
         ",\"grains\":" + std::to_string(w.grains) +
         ",\"mass_rate_kg_s\":" + num(w.mass_rate_kg_s) +
         ",\"mass_rate_ci95_kg_s\":" + num(w.mass_rate_ci95_kg_s) +
         ",\"trend_rel\":" + num(w.trend_rel) + "}";
    o += ",\"steady_reason\":null";
  } else {
    o += ",\"steady\":null,\"steady_reason\":\"" + r.steady_reason + "\"";
  }
  o += ",\"beverloo_C\":" + num(r.beverloo_C);
  o += ",\"fit_t0_s\":" + num(r.fit_t0_s) + ",\"fit_t1_s\":" + num(r.fit_t1_s);
  o += ",\"fit_points\":" + std::to_string(r.fit_points);
  o += ",\"t_empty_s\":" + (r.t_empty_s ? num(*r.t_empty_s) : std::string("null"));
  o += std::string(",\"jammed\":") + (r.jammed ? "true" : "false");
  o += ",\"stop_reason\":\"" + std::string(to_string(r.stop_reason)) + "\"";
  o += ",\"mass_initial_kg\":" + num(r.mass_initial_kg);
  o += ",\"mass_discharged_kg\":" + num(r.mass_discharged_kg);
  o += ",\"settle_time_s\":" + num(r.settle_time_s);
  o += ",\"worst_overlap_rel\":" + num(r.worst_overlap_rel);
  o += ",\"dt_s\":" + num(r.dt_s) + ",\"t_contact_s\":" + num(r.t_contact_s);
  o += ",\"steps\":" + std::to_string(r.steps);
  o += ",\"neighbor_rebuilds\":" + std::to_string(r.neighbor_rebuilds);
  o += ",\"wall_s\":" + num(r.wall_s);
  o += ",\"particle_steps_per_s\":" + num(r.particle_steps_per_s);
  o += ",\"threads\":" + std::to_string(r.threads);
  o += ",\"contact_kernel\":\"" + r.contact_kernel + "\"";
  o += ",\"pull_off_n\":" + num(r.pull_off_n);
  o += ",\"bond_number\":" + num(r.bond_number);
  o += std::string(",\"packing\":\"") + to_string(r.packing) + "\"";
  o += ",\"head_m\":" + (r.head_m > 0.0 ? num(r.head_m) : std::string("null"));
  o += ",\"grains_discharged\":" + std::to_string(r.grains_discharged);
  o += ",\"reinserted\":" + std::to_string(r.reinserted);
  o += ",\"reinsert_pending_max\":" + std::to_string(r.reinsert_pending_max);
  o += ",\"engine\":\"" + r.engine + "\"";
  o += ",\"ranks\":" + std::to_string(r.ranks);
  o += "}";
  return o;
}

namespace {
// `text` as a JSON string literal (RFC 8259: quote, backslash and control characters escaped).
std::string json_string(const std::string& text) {
  std::string o = "\"";
  for (const char ch : text) {
    const auto u = static_cast<unsigned char>(ch);
    if (ch == '"' || ch == '\\') {
      o += '\\';
      o += ch;
    } else if (ch == '\n') {
      o += "\\n";
    } else if (ch == '\t') {
      o += "\\t";
    } else if (u < 0x20) {
      char esc[8];
      std::snprintf(esc, sizeof esc, "\\u%04x", u);
      o += esc;
    } else {
      o += ch;
    }
  }
  return o + "\"";
}
}  // namespace

void write_outputs(const std::string& dir, const CaseConfig& cfg, const CaseResult& r) {
  std::filesystem::create_directories(dir);
  {
    std::FILE* f = std::fopen((dir + "/discharge.csv").c_str(), "w");
    if (f == nullptr) throw std::runtime_error("cannot write '" + dir + "/discharge.csv'");
    std::fprintf(f, "t_s,mass_kg\n");
    for (const auto& [t, m] : r.discharge) std::fprintf(f, "%.17g,%.17g\n", t, m);
    std::fclose(f);
  }
  std::FILE* f = std::fopen((dir + "/case.json").c_str(), "w");
  if (f == nullptr) throw std::runtime_error("cannot write '" + dir + "/case.json'");
  std::string note;
  for (char ch : r.coarse_graining_note) note += ch == '"' ? '\'' : ch;
  std::fprintf(f,
               "{\"dosekit_version\":\"%s\",\"command\":\"dem "
               "run\",\"seed\":%llu,\n\"coarse_graining\":\"%s\",\n\"config\":%s,\n\"result\":%s",
               code_version(), static_cast<unsigned long long>(cfg.seed), note.c_str(),
               config_to_json(cfg).c_str(), result_to_json(r).c_str());
  if (!r.engine_deck.empty()) {  // the deck that ran and the engine's own log, as JSON strings
    std::fprintf(f, ",\n\"liggghts_deck\":%s,\n\"liggghts_log\":%s",
                 json_string(r.engine_deck).c_str(), json_string(r.engine_log).c_str());
  }
  std::fprintf(f, "}\n");
  std::fclose(f);
}

}  // namespace dosekit::dem
