// CaseConfig: one list of fields drives TOML loading, text overrides, JSON and checkpoints.
#include <toml++/toml.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <sstream>

#include "dosekit/dem/case/config_fields.hpp"
#include "dosekit/dem/case/run.hpp"
#include "dosekit/dem/case/scenario/hopper.hpp"

namespace dosekit::dem {

CaseConfig default_case(const std::string& scenario) {
  CaseConfig c;
  c.scenario = scenario;
  if (scenario == "silo") {
    // Flat-bottomed 20 mm square box, 6 mm square orifice (D/d = 6), 2000 grains.
    c.width_m = 20.0e-3;
    c.orifice_m = 6.0e-3;
    c.particles = 2000;
  } else if (scenario == "slot") {
    // Quasi-2D wedge: 35 mm top, 6 mm slit, 60 deg throat, 6 mm periodic slice.
    c.width_m = 35.0e-3;
    c.orifice_m = 6.0e-3;
    c.particles = 3000;
  } else if (scenario != "fig8") {
    throw ConfigError("scenario", "scenario must be fig8, slot or silo, got '" + scenario + "'");
  }
  return c;
}

const char* to_string(ContactLaw law) {
  switch (law) {
    case ContactLaw::linear:
      return "linear";
    case ContactLaw::hertz:
      return "hertz";
  }
  return "unknown";
}

std::optional<ContactLaw> contact_law_from_string(std::string_view name) {
  if (name == "linear") return ContactLaw::linear;
  if (name == "hertz") return ContactLaw::hertz;
  return std::nullopt;
}

const char* to_string(CohesionModel model) {
  switch (model) {
    case CohesionModel::none:
      return "none";
    case CohesionModel::sjkr:
      return "sjkr";
    case CohesionModel::vdw:
      return "vdw";
  }
  return "unknown";
}

std::optional<CohesionModel> cohesion_model_from_string(std::string_view name) {
  if (name == "none") return CohesionModel::none;
  if (name == "sjkr") return CohesionModel::sjkr;
  if (name == "vdw") return CohesionModel::vdw;
  return std::nullopt;
}

const char* to_string(Packing packing) {
  switch (packing) {
    case Packing::poured:
      return "poured";
    case Packing::dense:
      return "dense";
  }
  return "unknown";
}

std::optional<Packing> packing_from_string(std::string_view name) {
  if (name == "poured") return Packing::poured;
  if (name == "dense") return Packing::dense;
  return std::nullopt;
}

std::string format_brief(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string format_double(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

namespace {

std::string json_string(const std::string& s) {
  std::string o = "\"";
  for (char ch : s) {
    if (ch == '"' || ch == '\\') {
      o += '\\';
      o += ch;
    } else if (static_cast<unsigned char>(ch) < 0x20) {
      char b[8];
      std::snprintf(b, sizeof b, "\\u%04x", static_cast<unsigned>(ch));
      o += b;
    } else {
      o += ch;
    }
  }
  return o + "\"";
}

struct TextSetter {
  const std::string& key;
  const std::string& value;
  bool found = false;
  void operator()(const char* name, std::string& f) {
    if (key == name) f = value, found = true;
  }
  void operator()(const char* name, ContactLaw& f) {
    if (key != name) return;
    const std::optional<ContactLaw> law = contact_law_from_string(value);
    if (!law) throw ConfigError(key, key + " must be linear or hertz, got '" + value + "'");
    f = *law;
    found = true;
  }
  void operator()(const char* name, CohesionModel& f) {
    if (key != name) return;
    const std::optional<CohesionModel> model = cohesion_model_from_string(value);
    if (!model) {
      throw ConfigError(key, key + " must be none, sjkr or vdw, got '" + value + "'");
    }
    f = *model;
    found = true;
  }
  void operator()(const char* name, Packing& f) {
    if (key != name) return;
    const std::optional<Packing> packing = packing_from_string(value);
    if (!packing) throw ConfigError(key, key + " must be poured or dense, got '" + value + "'");
    f = *packing;
    found = true;
  }
  void operator()(const char* name, double& f) {
    if (key != name) return;
    char* end = nullptr;
    const double v = std::strtod(value.c_str(), &end);
    if (value.empty() || end != value.c_str() + value.size() || !std::isfinite(v)) {
      throw ConfigError(key, key + ": expected a number, got '" + value + "'");
    }
    f = v;
    found = true;
  }
  void operator()(const char* name, std::int64_t& f) {
    if (key != name) return;
    char* end = nullptr;
    const long long v = std::strtoll(value.c_str(), &end, 10);
    if (value.empty() || end != value.c_str() + value.size()) {
      throw ConfigError(key, key + ": expected an integer, got '" + value + "'");
    }
    f = v;
    found = true;
  }
  void operator()(const char* name, std::uint64_t& f) {
    if (key != name) return;
    char* end = nullptr;
    const unsigned long long v = std::strtoull(value.c_str(), &end, 10);
    if (value.empty() || value[0] == '-' || end != value.c_str() + value.size()) {
      throw ConfigError(key, key + ": expected a non-negative integer, got '" + value + "'");
    }
    f = v;
    found = true;
  }
};

}  // namespace

void set_field(CaseConfig& cfg, const std::string& key, const std::string& value) {
  if (key == "cohesion_n") {
    // The constant pull-off force of earlier versions (no range, no dependence on the contact):
    // 0 (its old default, in old checkpoints and case files) is accepted and means nothing.
    char* end = nullptr;
    const double v = std::strtod(value.c_str(), &end);
    if (!value.empty() && end == value.c_str() + value.size() && v == 0.0) return;
    throw ConfigError(key,
                      "cohesion_n (a constant pull-off force) was removed: use cohesion_model "
                      "vdw or sjkr (--cohesion-model) with bond_lunar (--bond) or the law's "
                      "strength (hamaker_j, cohesion_energy_density_j_m3); see docs/ground_dem.md");
  }
  TextSetter s{key, value};
  visit_fields(cfg, s);
  if (!s.found) throw ConfigError(key, "unknown case key '" + key + "'");
}

std::string config_to_json(const CaseConfig& cfg) {
  std::string o = "{";
  bool first = true;
  auto key = [&](const char* name) {
    if (!first) o += ",";
    first = false;
    o += json_string(name) + ":";
  };
  struct V {
    decltype(key)& k;
    std::string& o;
    void operator()(const char* n, const std::string& f) { k(n), o += json_string(f); }
    void operator()(const char* n, const ContactLaw& f) { k(n), o += json_string(to_string(f)); }
    void operator()(const char* n, const CohesionModel& f) { k(n), o += json_string(to_string(f)); }
    void operator()(const char* n, const Packing& f) { k(n), o += json_string(to_string(f)); }
    void operator()(const char* n, const double& f) {
      k(n);
      o += std::isfinite(f) ? format_double(f) : "null";
    }
    void operator()(const char* n, const std::int64_t& f) { k(n), o += std::to_string(f); }
    void operator()(const char* n, const std::uint64_t& f) { k(n), o += std::to_string(f); }
  } v{key, o};
  visit_fields(cfg, v);
  return o + "}";
}

std::string config_to_text(const CaseConfig& cfg) {
  std::string o;
  struct V {
    std::string& o;
    void operator()(const char* n, const std::string& f) { o += std::string(n) + "=" + f + "\n"; }
    void operator()(const char* n, const ContactLaw& f) {
      o += std::string(n) + "=" + to_string(f) + "\n";
    }
    void operator()(const char* n, const CohesionModel& f) {
      o += std::string(n) + "=" + to_string(f) + "\n";
    }
    void operator()(const char* n, const Packing& f) {
      o += std::string(n) + "=" + to_string(f) + "\n";
    }
    void operator()(const char* n, const double& f) {
      o += std::string(n) + "=" + format_double(f) + "\n";
    }
    void operator()(const char* n, const std::int64_t& f) {
      o += std::string(n) + "=" + std::to_string(f) + "\n";
    }
    void operator()(const char* n, const std::uint64_t& f) {
      o += std::string(n) + "=" + std::to_string(f) + "\n";
    }
  } v{o};
  visit_fields(cfg, v);
  return o;
}

CaseConfig config_from_text(const std::string& text) {
  CaseConfig cfg;
  std::stringstream ss(text);
  std::string line;
  while (std::getline(ss, line)) {
    const auto eq = line.find('=');
    if (eq == std::string::npos) continue;
    set_field(cfg, line.substr(0, eq), line.substr(eq + 1));
  }
  return cfg;
}

CaseConfig load_case_toml(const std::string& path) {
  toml::table tbl;
  try {
    tbl = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    std::ostringstream m;
    m << path << ":" << e.source().begin.line << ": " << e.description();
    throw std::runtime_error(m.str());
  }
  std::string scenario = "fig8";
  if (auto s = tbl["scenario"].value<std::string>())
    scenario = *s;
  else if (tbl.contains("scenario"))
    throw std::runtime_error(path + ": key 'scenario' must be a string");
  CaseConfig cfg = default_case(scenario);
  for (const auto& [k, node] : tbl) {
    const std::string key(k.str());
    std::string text;
    if (node.is_string())
      text = *node.value<std::string>();
    else if (node.is_integer())
      text = std::to_string(*node.value<std::int64_t>());
    else if (node.is_floating_point())
      text = format_double(*node.value<double>());
    else if (node.is_boolean())
      text = *node.value<bool>() ? "1" : "0";
    else
      throw std::runtime_error(path + ": key '" + key + "' must be a number or a string");
    try {
      set_field(cfg, key, text);
    } catch (const ConfigError& e) {
      throw std::runtime_error(path + ": key '" + key + "': " + e.what());
    }
  }
  return cfg;
}

namespace {
void require(bool ok, const char* field, const std::string& msg) {
  if (!ok) throw ConfigError(field, std::string(field) + " " + msg);
}

}  // namespace

namespace {
// The cohesion fields: the model's own parameters only, its strength given once (directly or
// by bond_lunar), and SJKR only with the Hertz law.
void validate_cohesion(const CaseConfig& c) {
  require(c.cohesion_energy_density_j_m3 >= 0.0, "cohesion_energy_density_j_m3",
          "must be >= 0 (J/m^3)");
  require(c.hamaker_j >= 0.0, "hamaker_j", "must be >= 0 (J)");
  require(c.vdw_cutoff_m >= 0.0, "vdw_cutoff_m", "must be >= 0 (m)");
  require(c.vdw_min_separation_m > 0.0, "vdw_min_separation_m", "must be > 0 (m)");
  require(c.bond_lunar >= 0.0, "bond_lunar", "must be >= 0");
  const bool sjkr = c.cohesion_model == CohesionModel::sjkr;
  const bool vdw = c.cohesion_model == CohesionModel::vdw;
  require(c.bond_lunar == 0.0 || sjkr || vdw, "bond_lunar",
          "needs a cohesion model (cohesion_model sjkr or vdw)");
  require(c.cohesion_energy_density_j_m3 == 0.0 || sjkr, "cohesion_energy_density_j_m3",
          "is the SJKR law's: it needs cohesion_model sjkr");
  require(c.hamaker_j == 0.0 || vdw, "hamaker_j",
          "is the van der Waals law's: it needs "
          "cohesion_model vdw");
  require(c.vdw_cutoff_m == 0.0 || vdw, "vdw_cutoff_m",
          "is the van der Waals law's: it needs cohesion_model vdw");
  if (sjkr) {
    // With the linear spring both the spring and k_c A grow as the overlap: a pull-off of a
    // few grain weights needs k_c A to cancel nearly all of k_n d, leaving a contact far softer
    // than k_n (LIGGGHTS: "derived for the Hertzian style, may not be appropriate for the
    // Hookean styles").
    require(c.contact == ContactLaw::hertz, "cohesion_model",
            "sjkr needs contact = hertz (with the linear spring the cohesion cancels the "
            "stiffness); use vdw with the linear law");
    require((c.bond_lunar > 0.0) != (c.cohesion_energy_density_j_m3 > 0.0), "bond_lunar",
            "or cohesion_energy_density_j_m3: give exactly one (the SJKR strength)");
  }
  if (vdw) {
    require((c.bond_lunar > 0.0) != (c.hamaker_j > 0.0), "bond_lunar",
            "or hamaker_j: give exactly one (the van der Waals strength)");
    require(c.vdw_cutoff_m > c.vdw_min_separation_m && c.vdw_cutoff_m <= c.diameter_m,
            "vdw_cutoff_m",
            "must lie in (vdw_min_separation_m, diameter_m] (the force's range), got " +
                format_double(c.vdw_cutoff_m));
  }
}
}  // namespace

namespace {
// The constant head: inside the container, and a fill that reaches it.
void validate_head(const CaseConfig& c) {
  require(c.head_m >= 0.0, "head_m", "must be >= 0 (m, 0 = no constant head)");
  require(c.steady_ci_rel >= 0.0 && c.steady_ci_rel < 1.0, "steady_ci_rel", "must be in [0, 1)");
  require(c.fill_friction >= 0.0, "fill_friction", "must be >= 0");
  if (c.head_m == 0.0) {
    require(c.particles > 0 || !c.init_bed_csv.empty(), "particles",
            "0 (as many as the head needs) needs head_m > 0");
    return;
  }
  const double top = container_top_m(c);
  require(c.head_m <= top, "head_m",
          "is above the container: a head of " + format_brief(c.head_m) + " m asked, the " +
              c.scenario + " container's top is " + format_brief(top) +
              " m above the outlet (raise box_height_m)");
  if (!c.init_bed_csv.empty()) return;  // the bed's own height is checked once it is read
  const std::int64_t need = head_fill_grains(c);
  require(c.particles == 0 || c.particles >= need, "particles",
          "too few for the head: " + format_brief(c.head_m) + " m needs at least " +
              std::to_string(need) + " grains, " + std::to_string(c.particles) +
              " asked (give 0 for as many as the head needs)");
  if (c.scenario == "fig8") {
    const std::int64_t fit = fig8_capacity_grains(c);
    require(std::max(need, c.particles) <= fit, "head_m",
            "does not fit in the fig8 box: a head of " + format_brief(c.head_m) + " m needs " +
                std::to_string(need) + " grains, " + std::to_string(fit) +
                " fit below the top of the box at porosity " + format_brief(kLoosePorosity) +
                " (raise box_height_m)");
  }
}
}  // namespace

StepLimits step_limits(const CaseConfig& c) {
  const double d_min = 2.0 * c.diameter_m / (1.0 + c.size_ratio);
  const double m_min = c.density_kg_m3 * std::numbers::pi / 6.0 * d_min * d_min * d_min;
  StepLimits s{};
  if (c.contact == ContactLaw::hertz) {
    // Rayleigh time of the smallest grain; LIGGGHTS' guidance is dt < 0.2 T_R.
    const double shear = c.young_pa / (2.0 * (1.0 + c.poisson));
    s.t_contact_s = std::numbers::pi * 0.5 * d_min * std::sqrt(c.density_kg_m3 / shear) /
                    (0.1631 * c.poisson + 0.8766);
    s.dt_max_s = 0.2 * s.t_contact_s;
    s.dt_auto_s = 0.1 * s.t_contact_s;
  } else {
    // Half-period of the grain-wall spring of the lightest grain (m* = m).
    s.t_contact_s = std::numbers::pi * std::sqrt(m_min / c.stiffness_n_m);
    s.dt_max_s = s.t_contact_s / 10.0;
    s.dt_auto_s = s.t_contact_s / 25.0;
  }
  return s;
}

std::int64_t fig8_capacity_grains(const CaseConfig& c) {
  auto frustum = [](double h, double a, double b) { return h / 3.0 * (a * a + a * b + b * b); };
  const double hs = c.stage_height_m;
  const double volume = frustum(hs, c.orifice_m, c.stage1_out_m) +
                        frustum(hs, c.stage1_out_m, c.width_m) +
                        c.width_m * c.width_m * c.box_height_m;
  const double d = c.diameter_m, sd = c.diameter_sd_rel;
  const double grain = std::numbers::pi / 6.0 * d * d * d * (1.0 + 3.0 * sd * sd);
  return static_cast<std::int64_t>(std::floor(volume * (1.0 - kLoosePorosity) / grain));
}

double container_top_m(const CaseConfig& c) {
  if (c.scenario == "fig8") return 2.0 * c.stage_height_m + c.box_height_m;
  if (c.scenario == "slot") {
    const double half = 0.5 * c.throat_angle_deg * std::numbers::pi / 180.0;
    return 0.5 * (c.width_m - c.orifice_m) / std::tan(half) + c.box_height_m;
  }
  return c.box_height_m;  // silo: a flat floor under a straight box
}

std::int64_t head_fill_grains(const CaseConfig& c) {
  if (c.head_m <= 0.0) return 0;
  const double d_max = c.size_ratio * 2.0 * c.diameter_m / (1.0 + c.size_ratio);
  const Scenario sc = build_scenario(c, d_max);
  const double volume = hopper_volume(sc, 0.0, c.head_m + 2.0 * d_max);
  const double d = c.diameter_m, sd = c.diameter_sd_rel;
  const double grain = std::numbers::pi / 6.0 * d * d * d * (1.0 + 3.0 * sd * sd);
  return static_cast<std::int64_t>(std::ceil(volume * (1.0 - kDensePorosity) / grain));
}

void validate(const CaseConfig& c) {
  require(c.scenario == "fig8" || c.scenario == "slot" || c.scenario == "silo", "scenario",
          "must be fig8, slot or silo, got '" + c.scenario + "'");
  require(c.g_m_s2 > 0.0, "g_m_s2", "must be > 0 (m/s^2), got " + format_double(c.g_m_s2));
  require(c.diameter_m > 0.0, "diameter_m", "must be > 0, got " + format_double(c.diameter_m));
  require(c.diameter_sd_rel >= 0.0 && c.diameter_sd_rel < 1.0, "diameter_sd_rel",
          "must be in [0, 1)");
  require(c.size_ratio >= 1.0 && c.size_ratio <= 3.0, "size_ratio", "must be in [1, 3]");
  require(c.orifice_m > 0.0, "orifice_m", "must be > 0, got " + format_double(c.orifice_m));
  require(c.width_m > c.orifice_m, "width_m",
          "must exceed the orifice, got " + format_double(c.width_m));
  const double d_max = c.size_ratio * 2.0 * c.diameter_m / (1.0 + c.size_ratio);
  require(c.orifice_m > d_max, "orifice_m",
          "must exceed the largest grain, d_max " + format_double(d_max) +
              " m (a narrower outlet cannot discharge), got " + format_double(c.orifice_m));
  if (c.scenario == "fig8") {
    require(c.stage1_out_m > c.orifice_m && c.stage1_out_m < c.width_m, "stage1_out_m",
            "must lie between the orifice and the width");
    require(c.stage_height_m > 0.0, "stage_height_m", "must be > 0");
    require(c.box_height_m > 0.0, "box_height_m", "must be > 0");
    if (c.init_bed_csv.empty() && c.particles > 0) {
      const std::int64_t fit = fig8_capacity_grains(c);
      require(c.particles <= fit, "particles",
              "does not fit in the fig8 box: " + std::to_string(c.particles) + " grains asked, " +
                  std::to_string(fit) + " fit below the top of the " +
                  format_double(c.box_height_m) + " m box at porosity " +
                  format_double(kLoosePorosity));
    }
  }
  require(c.throat_angle_deg > 0.0 && c.throat_angle_deg < 180.0, "throat_angle_deg",
          "must be in (0, 180)");
  require(c.slot_thickness_m > 0.0, "slot_thickness_m", "must be > 0");
  // The native engine holds every grain in one process; LIGGGHTS spreads them over its ranks.
  const bool distributed = c.engine == "liggghts";
  require(c.particles >= 0 && c.particles <= (distributed ? 1000000000 : 20000000), "particles",
          std::string("must be in [0, ") + (distributed ? "1e9" : "2e7") +
              "] (0: as many as head_m needs), got " + std::to_string(c.particles));
  // The deck's re-insertion layer (fix insert/pack) is a block across the straight box.
  require(
      !distributed || c.head_m == 0.0 || c.scenario != "fig8" || c.head_m >= 2.0 * c.stage_height_m,
      "head_m",
      "with engine liggghts must reach fig8's straight box (2 x stage_height_m = " +
          format_brief(2.0 * c.stage_height_m) + " m above the outlet), got " +
          format_brief(c.head_m) + " m: its re-insertion layer spans the box");
  require(!distributed || c.packing == Packing::poured, "packing",
          "(--packing dense) is not available with engine liggghts (the deck settles the bed "
          "under the case's friction); settle a dense bed natively and pass it with --init");
  validate_head(c);
  require(c.density_kg_m3 > 0.0, "density_kg_m3", "must be > 0");
  require(c.friction >= 0.0, "friction", "must be >= 0, got " + format_double(c.friction));
  require(c.wall_friction >= 0.0, "wall_friction", "must be >= 0");
  require(c.restitution > 0.0 && c.restitution <= 1.0, "restitution",
          "must be in (0, 1], got " + format_double(c.restitution));
  require(c.stiffness_n_m > 0.0, "stiffness_n_m",
          "must be > 0, got " + format_double(c.stiffness_n_m));
  require(c.tangential_stiffness_ratio > 0.0, "tangential_stiffness_ratio", "must be > 0");
  require(c.young_pa > 0.0, "young_pa", "must be > 0");
  require(c.poisson >= 0.0 && c.poisson < 0.5, "poisson", "must be in [0, 0.5)");
  require(c.rolling_friction >= 0.0, "rolling_friction", "must be >= 0");
  validate_cohesion(c);
  require(c.skin_rel > 0.0 && c.skin_rel <= 1.0, "skin_rel", "must be in (0, 1]");
  require(c.threads >= 1 && c.threads <= 256, "threads", "must be in [1, 256]");
  require(c.t_max_s > 0.0, "t_max_s", "must be > 0");
  require(c.jam_window_s > 0.0, "jam_window_s", "must be > 0");
  require(c.settle_t_max_s >= 0.0, "settle_t_max_s", "must be >= 0");
  require(c.settle_ke_rel > 0.0, "settle_ke_rel", "must be > 0");
  require(c.fit_lo >= 0.0 && c.fit_lo < c.fit_hi && c.fit_hi <= 1.0, "fit_lo",
          "and fit_hi must satisfy 0 <= fit_lo < fit_hi <= 1");
  require(c.vtk_every >= 0, "vtk_every", "must be >= 0");
  require(c.checkpoint_every >= 0, "checkpoint_every", "must be >= 0");
  require(c.kill_after_steps >= 0, "kill_after_steps", "must be >= 0");
  require(c.dt_s >= 0.0, "dt_s", "must be >= 0 (0 = auto)");
  require(c.engine == "native" || c.engine == "liggghts", "engine",
          "must be native or liggghts, got '" + c.engine + "'");
  require(c.ranks >= 1 && c.ranks <= 100000, "ranks", "must be in [1, 1e5]");
  require(c.engine == "liggghts" || c.ranks == 1, "ranks",
          "must be 1 with the native engine (it runs on one node: use threads), got " +
              std::to_string(c.ranks));
  require(!c.mpirun.empty(), "mpirun", "must name a launcher command");
  const StepLimits lim = step_limits(c);
  if (c.dt_s > lim.dt_max_s) {
    throw ConfigError(
        "dt_s", "dt_s " + format_double(c.dt_s) + " s exceeds the limit " +
                    format_double(lim.dt_max_s) + " s (" +
                    (c.contact == ContactLaw::hertz ? "0.2 x Rayleigh time " : "t_c/10, t_c ") +
                    format_double(lim.t_contact_s) + " s of the lightest grain)");
  }
}

}  // namespace dosekit::dem
