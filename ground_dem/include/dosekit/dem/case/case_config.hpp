// The inputs of one DEM case: CaseConfig (every field with its unit and default), the
// scenario defaults, the TOML and text readers, validation and the step limits it implies.
// Context: host only (allocates, may throw ConfigError).
#pragma once

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

#include "dosekit/flight/units.hpp"

namespace dosekit::dem {

/// The normal contact law of a case (the tangential, rolling and cohesion parts compose with
/// either).
enum class ContactLaw : std::uint8_t {
  linear,  ///< linear spring-dashpot (Table 1)
  hertz,   ///< Hertz-Mindlin
};
/// "linear" | "hertz": the name in TOML, on the command line and in JSON.
[[nodiscard]] const char* to_string(ContactLaw law);
/// The law named `name`; nullopt for any other text.
[[nodiscard]] std::optional<ContactLaw> contact_law_from_string(std::string_view name);

/// The cohesion law of a case, added to either normal law (docs/ground_dem.md, Cohesion).
enum class CohesionModel : std::uint8_t {
  none,  ///< no cohesion
  sjkr,  ///< simplified JKR (LIGGGHTS): cohesion energy density x contact area; Hertz only
  vdw,   ///< van der Waals (Hamaker) with a minimum separation and a cut-off: acts before contact
};
/// "none" | "sjkr" | "vdw": the name in TOML, on the command line and in JSON.
[[nodiscard]] const char* to_string(CohesionModel model);
/// The model named `name`; nullopt for any other text.
[[nodiscard]] std::optional<CohesionModel> cohesion_model_from_string(std::string_view name);

/// How the bed is packed before the gate opens (docs/ground_dem.md, Packing).
enum class Packing : std::uint8_t {
  poured,  ///< settles under the case's own friction (porosity 0.43-0.44 for Table 1 grains)
  dense,   ///< settles with fill_friction (mu_r = 0), then the friction is restored and the
           ///< bed settles again: the paper's porosity 0.36
};
/// "poured" | "dense": the name in TOML, on the command line and in JSON.
[[nodiscard]] const char* to_string(Packing packing);
/// The protocol named `name`; nullopt for any other text.
[[nodiscard]] std::optional<Packing> packing_from_string(std::string_view name);

/// Lunar surface gravity (m/s^2), the reference of bond_lunar.
inline constexpr double kLunarG_m_s2 = 1.62;

/// Invalid case input. `field()` is the CaseConfig field at fault (e.g. "dt_s"), so a front end
/// can name its own option for it.
class ConfigError : public std::invalid_argument {
 public:
  ConfigError(std::string field, const std::string& message)
      : std::invalid_argument(message), m_field(std::move(field)) {}
  [[nodiscard]] const std::string& field() const { return m_field; }

 private:
  std::string m_field;
};

/// Every input of a case. Defaults are those of the default scenario (fig8) with the
/// coarse-graining choice of docs/ground_dem.md: 1 mm grains and a reduced stiffness of 1e4 N/m
/// (Table 1 has 1e8 N/m; set stiffness_n_m = 1e8 to restore it).
struct CaseConfig {
  std::string scenario = "fig8";  ///< "fig8" | "slot" | "silo"
  // --- gravity ---
  double g_m_s2 = flight::kG0;  ///< constant gravity along -z (m/s^2), used without a profile
  std::string g_profile_csv;    ///< optional CSV `t_s,gx,gy,gz` or `t_s,g` (along -z); overrides g
  // --- geometry ---
  double diameter_m = 1.0e-3;        ///< mean grain diameter (m)
  double diameter_sd_rel = 0.1;      ///< standard deviation / mean of the normal size distribution
  double size_ratio = 1.6;           ///< truncation: d_max / d_min (mean in the middle)
  double orifice_m = 10.0e-3;        ///< outlet side (fig8, silo: square) or slit width (slot) (m)
  double width_m = 35.0e-3;          ///< box side (fig8, silo) or wedge top width (slot) (m)
  double box_height_m = 18.0e-3;     ///< fig8: height of the straight box above the stages (m)
  double stage1_out_m = 22.0e-3;     ///< fig8: side at the bottom of the first converging stage (m)
  double stage_height_m = 4.0e-3;    ///< fig8: height of each converging stage (m)
  double throat_angle_deg = 60.0;    ///< slot: full angle between the two wedge walls (deg)
  double slot_thickness_m = 6.0e-3;  ///< slot: periodic length along the slit (m)
  /// Number of grains to insert; 0 = as many as head_m needs (head_fill_grains).
  std::int64_t particles = 12000;
  std::string init_bed_csv;           ///< optional bed `x_m,y_m,z_m,d_m` instead of insertion
  Packing packing = Packing::poured;  ///< how the bed settles before the gate opens
  /// Packing::dense: grain-grain and grain-wall mu while it settles (0.05 packs 1 mm grains of
  /// sd 0.1 to porosity 0.360; 0 packs partly ordered, 0.337; docs/ground_dem.md, Packing)
  double fill_friction = 0.05;
  /// Constant head (m above the outlet, 0 = off): every grain that leaves is put back, at rest,
  /// at a free spot of a layer above the bed and at least this high, so the fill never sinks
  /// below it (docs/ground_dem.md, Constant head). At most the container's top (container_top_m).
  double head_m = 0.0;
  /// With head_m: stop once the steady window's 95 % interval is within this fraction of its
  /// rate (StopReason::steady; 0 = run to t_max_s).
  double steady_ci_rel = 0.02;
  // --- material (Table 1) ---
  double density_kg_m3 = 2900.0;
  double friction = 0.6;                    ///< grain-grain Coulomb friction
  double wall_friction = 0.6;               ///< grain-wall Coulomb friction
  double restitution = 0.5;                 ///< normal restitution (damping from it)
  ContactLaw contact = ContactLaw::linear;  ///< normal contact law
  double stiffness_n_m = 1.0e4;             ///< linear normal stiffness kn (N/m)
  double tangential_stiffness_ratio = 1.0;  ///< kt / kn (Table 1: ks = kn)
  double young_pa = 5.0e6;                  ///< Hertz: Young's modulus (Pa)
  double poisson = 0.25;                    ///< Hertz: Poisson ratio
  double rolling_friction = 0.0;            ///< rolling resistance coefficient mu_r (EPSD model)
  // --- cohesion (docs/ground_dem.md): the law's strength is either given or set by bond_lunar
  CohesionModel cohesion_model = CohesionModel::none;
  double cohesion_energy_density_j_m3 = 0.0;  ///< SJKR: k_c (J/m^3)
  double hamaker_j = 0.0;                     ///< vdW: Hamaker constant A_H (J)
  double vdw_cutoff_m = 0.0;                  ///< vdW: no force at surface gaps >= this (m)
  double vdw_min_separation_m = 4.0e-10;      ///< vdW: the force is held at its value here (m)
  /// > 0: sets k_c or A_H so that two mean grains' pull-off force is bond_lunar x a mean
  /// grain's weight at kLunarG_m_s2, whatever the stiffness (0: the strength as given).
  double bond_lunar = 0.0;
  // --- numerics ---
  double dt_s = 0.0;       ///< 0 = auto (t_c / 25); refused above t_c / 10
  double skin_rel = 0.25;  ///< Verlet skin / mean diameter
  std::uint64_t seed = 1;
  std::int64_t threads = 1;
  // --- schedule ---
  double t_max_s = 10.0;          ///< discharge time limit after the gate opens (s)
  double jam_window_s = 0.25;     ///< no discharge for this long with the gate open => stop (s)
  double settle_t_max_s = 2.0;    ///< settling time limit with the gate shut (s)
  double settle_ke_rel = 1.0e-4;  ///< settled when KE / (N m g d) falls below this
  double fit_lo = 0.2;            ///< steady part: fraction of discharged mass where the fit starts
  double fit_hi = 0.8;            ///< ... and where it ends
  std::int64_t vtk_every = 0;     ///< write a VTK frame every N steps (0 = never)
  std::int64_t checkpoint_every = 0;  ///< write DIR/checkpoint.bin every N steps (0 = never)
  std::int64_t kill_after_steps = 0;  ///< test aid: stop as if killed after N steps (0 = never)
  std::string out_dir;                ///< where VTK frames / checkpoints / the settled bed go
  // --- engine (docs/scale-out.md) ---
  std::string engine = "native";  ///< "native" (ground_dem, OpenMP) | "liggghts" (MPI)
  std::int64_t ranks = 1;         ///< liggghts: MPI ranks (`mpirun -np ranks`)
  std::string mpirun = "mpirun";  ///< liggghts: the launcher command that `-np N` follows
};

/// Scenario defaults (fig8, slot or silo) before any user override.
CaseConfig default_case(const std::string& scenario);
/// Reads a TOML case file: keys are CaseConfig field names; `scenario` picks the defaults.
/// Throws std::runtime_error naming the file and the bad key (unknown key, wrong type).
CaseConfig load_case_toml(const std::string& path);
/// Applies one `key = value` given as text (same keys as TOML), e.g. from a sweep.
void set_field(CaseConfig& cfg, const std::string& key, const std::string& value);
/// Every input as a JSON object (ordered as CaseConfig), for sidecars and the sweep store.
std::string config_to_json(const CaseConfig& cfg);
/// Throws ConfigError naming the field for any value out of its domain, and for a case that
/// cannot be a discharge: an outlet no wider than the largest grain, a fig8 fill that does not
/// fit in its box.
void validate(const CaseConfig& cfg);

/// The loosest porosity of a settled bed that fig8_capacity_grains allows for (the poured,
/// unvibrated beds of the default material settle at 0.43-0.44).
inline constexpr double kLoosePorosity = 0.45;
/// How many grains of the case's size distribution the fig8 hopper holds up to the top of its
/// box (the two stages and box_height_m of box) at porosity kLoosePorosity: the container's
/// volume x (1 - porosity) / the mean grain volume (pi/6) d^3 (1 + 3 sd_rel^2).
[[nodiscard]] std::int64_t fig8_capacity_grains(const CaseConfig& cfg);

/// Top of the container above the outlet (m): the converging part (fig8: two stages; slot: the
/// wedge; silo: none) plus box_height_m of straight box.
[[nodiscard]] double container_top_m(const CaseConfig& cfg);
/// The densest packing a fill is sized for (random close packing of the case's spheres).
inline constexpr double kDensePorosity = 0.36;
/// The grains a constant head needs: the hopper's volume up to head_m + 2 d_max at porosity
/// kDensePorosity over the mean grain volume, so that a settled bed of any protocol reaches
/// head_m (0 without a head).
[[nodiscard]] std::int64_t head_fill_grains(const CaseConfig& cfg);

/// Time-step limits of a case (s): the contact time of the stiffest, lightest contact
/// (grain-wall, smallest grain), the largest accepted step (t_c/10), the auto step (t_c/25).
struct StepLimits {
  double t_contact_s;
  double dt_max_s;
  double dt_auto_s;
};
StepLimits step_limits(const CaseConfig& cfg);

}  // namespace dosekit::dem
