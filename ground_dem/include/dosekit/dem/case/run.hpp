// One DEM case end to end: configuration (TOML / CLI), fill, settle, discharge, result.
// This is the API that `dosekit dem run` and the sweep store build on.
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "dosekit/dem/case/case_config.hpp"
#include "dosekit/dem/case/steady_fit.hpp"
#include "dosekit/dem/engine/contact/contact_model.hpp"

namespace dosekit::dem {

/// Why a run ended.
enum class StopReason : std::uint8_t {
  empty,   ///< every grain left, or none is left above the outlet
  jammed,  ///< no discharge for jam_window_s with grains above the outlet
  t_max,   ///< the discharge time limit t_max_s
  killed,  ///< kill_after_steps (test aid): the run stops as if killed
  steady,  ///< under a constant head, the steady window's interval reached steady_ci_rel
};
/// "empty" | "jammed" | "t_max" | "killed" | "steady": the name in JSON and messages.
[[nodiscard]] const char* to_string(StopReason reason);

struct CaseResult {
  std::size_t particles = 0;        ///< grains in the settled bed
  double porosity = 0.0;            ///< settled bed (slab away from the surface and floor)
  double bulk_density_kg_m3 = 0.0;  ///< density * (1 - porosity)
  /// The steady window's rate when one qualifies (mass_rate_steady), else the least-squares
  /// slope between fit_lo and fit_hi of the discharged mass: a transient, not a reference.
  double mass_rate_kg_s = 0.0;
  bool mass_rate_steady = false;
  /// The steady window (find_steady_window: after 5 sqrt(D/g), while the bed is >= 2 D deep),
  /// or none, with steady_reason saying why.
  std::optional<SteadyWindow> steady;
  std::string steady_reason;
  /// Beverloo's C of the steady rate, k = 1.5, the orifice's own form (square for fig8 and
  /// silo, the slot form over the periodic length for slot); NaN without a steady window.
  double beverloo_C =
      std::numeric_limits<double>::quiet_NaN();  ///< steady rate, slope of the linear fit
  double mass_rate_ci95_kg_s = 0.0;              ///< half-width of its 95 % confidence interval
  double fit_t0_s = 0.0, fit_t1_s = 0.0;         ///< time window of the fit (after the gate opened)
  std::size_t fit_points = 0;
  std::optional<double> t_empty_s;  ///< time of the last discharge when emptied
  bool jammed = false;
  StopReason stop_reason = StopReason::t_max;
  double mass_initial_kg = 0.0;
  double mass_discharged_kg = 0.0;
  double settle_time_s = 0.0;
  double worst_overlap_rel = 0.0;  ///< largest overlap / diameter seen in the run
  double dt_s = 0.0;
  double t_contact_s = 0.0;
  std::uint64_t steps = 0;
  std::uint64_t neighbor_rebuilds = 0;
  double wall_s = 0.0;
  double particle_steps_per_s = 0.0;
  int threads = 1;
  /// The contact-law kernel that ran (contact_batch.hpp: "linear-avx512", ..., "generic"); the
  /// results do not depend on it, only the speed.
  std::string contact_kernel;
  double pull_off_n = 0.0;  ///< pull-off force of two mean grains (N; 0 without cohesion)
  /// Bo = pull_off_n / (m g) of a mean grain at the case's g (at the gate opening where a
  /// profile is given); NaN (null in JSON) without cohesion.
  double bond_number = 0.0;
  std::vector<std::pair<double, double>> discharge;  ///< (t_s after opening, discharged mass kg)
  Packing packing = Packing::poured;                 ///< the fill protocol of the settled bed
  double head_m = 0.0;                               ///< the constant head (m; 0 = a draining run)
  std::uint64_t grains_discharged = 0;               ///< grains that left through the outlet
  std::uint64_t reinserted = 0;                      ///< grains put back to hold the head
  std::uint64_t reinsert_pending_max = 0;  ///< most grains that ever waited for a free spot
  std::string coarse_graining_note;        ///< the stiffness / upscaling statement for every output
  std::string engine = "native";           ///< the engine that ran the case (CaseConfig::engine)
  int ranks = 1;                           ///< its MPI ranks (1 for the native engine)
  std::string engine_deck;                 ///< liggghts: the input deck that ran (empty for native)
  std::string engine_log;                  ///< liggghts: its log file (empty for native)
};

struct Scenario;
/// The rate fits of a discharge, the same for every engine: the least-squares slope between
/// fit_lo and fit_hi of r.discharge, then the steady window (find_steady_window: after
/// 5 sqrt(D/g) at g_open, while the bed is >= 2 D deep at r.bulk_density_kg_m3) and its
/// Beverloo C. `opened` false: steady_reason "the gate never opened".
void fit_discharge(const CaseConfig& cfg, const Scenario& sc, double g_open_m_s2, bool opened,
                   std::size_t particles_settled, double mass_initial_kg, CaseResult& r);
/// The stiffness / upscaling statement of a case.
[[nodiscard]] std::string coarse_note(const CaseConfig& cfg);

/// The contact law of a case with Coulomb friction mu (the grain-grain and the grain-wall laws
/// differ only in it): normal, tangential, rolling and cohesion parts, the cohesion's strength
/// set from bond_lunar where that is given (pull_off.hpp).
[[nodiscard]] ContactModel case_contact_law(const CaseConfig& c, double mu);
/// Mass of a grain of the mean diameter (kg).
[[nodiscard]] double mean_grain_mass_kg(const CaseConfig& c);
/// The pull-off force of two mean grains under the case's law (N; 0 without cohesion).
[[nodiscard]] double pull_off_mean_n(const CaseConfig& c);
/// Bo = pull_off_mean_n / (m g) of a mean grain at gravity g; NaN without cohesion.
[[nodiscard]] double bond_number(const CaseConfig& c, double g_m_s2);

/// Called about every 0.01 s of simulated time (never from a worker thread).
using ProgressFn = std::function<void(double t_sim_s, double mass_out_kg, std::size_t left)>;

/// Runs the whole case. Throws ConfigError for bad input, std::runtime_error for I/O.
CaseResult run_case(const CaseConfig& cfg, const ProgressFn& progress = {});
/// Continues a killed run from DIR/checkpoint.bin (the config is stored in it).
/// `kill_after_steps` > 0 stops again (test aid); `threads` > 0 overrides the stored count
/// (results do not depend on it).
CaseResult resume_case(const std::string& dir, const ProgressFn& progress = {},
                       std::int64_t kill_after_steps = 0, std::int64_t threads = 0);
/// The config stored in DIR/checkpoint.bin.
CaseConfig checkpoint_config(const std::string& dir);

/// Result as a JSON object (every CaseResult field but the discharge curve).
std::string result_to_json(const CaseResult& r);
/// Writes DIR/discharge.csv (`t_s,mass_kg`) and DIR/case.json (version, every input, the
/// result, timings, the coarse-graining statement). Creates DIR.
void write_outputs(const std::string& dir, const CaseConfig& cfg, const CaseResult& r);
/// The code version stamped into outputs.
const char* code_version();

}  // namespace dosekit::dem
