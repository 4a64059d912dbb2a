// The LIGGGHTS backend of a case (CaseConfig::engine = "liggghts"; docs/scale-out.md): the same
// CaseConfig written as a LIGGGHTS 3.8 input deck (the scenario's walls as STL meshes, the bed,
// the contact law, g(t) as a time-varying `fix gravity`, the gate as a mesh removed at the
// opening), run under MPI (`mpirun -np N liggghts -in in.case`), and the discharged mass
// against time read back into the same CaseResult as the native engine's.
// Context: host only (allocates, spawns processes, may throw ConfigError / runtime_error).
#pragma once

#include <string>
#include <vector>

#include "dosekit/dem/case/case_config.hpp"
#include "dosekit/dem/case/run.hpp"

namespace dosekit::dem {

/// Throws ConfigError naming the CaseConfig field of an option the deck cannot express
/// (van der Waals cohesion, the periodic slot, checkpoints, VTK frames, threads > 1).
void check_liggghts_case(const CaseConfig& cfg);
/// Throws ConfigError (field "engine" or "mpirun") saying what to install when `liggghts` or
/// the launcher (the first word of cfg.mpirun) is not an executable on PATH.
void check_liggghts_installed(const CaseConfig& cfg);

/// Every file of a case's LIGGGHTS run: name (in the run directory) and text.
struct LiggghtsInputs {
  std::vector<std::pair<std::string, std::string>> files;  ///< in.case, bed.data, *.stl
  std::size_t grains = 0;                                  ///< atoms in bed.data
  double dt_s = 0.0;                                       ///< the step the deck uses
  double z_remove_m = 0.0;  ///< the box floor: atoms below it are lost (discharged)
  [[nodiscard]] const std::string& text(const std::string& name) const;
};
/// The deck, the bed and the meshes of `cfg` (checked with check_liggghts_case and validate).
/// The bed is cfg.init_bed_csv, or the native engine's insertion lattice of the same seed.
[[nodiscard]] LiggghtsInputs liggghts_inputs(const CaseConfig& cfg);

/// Runs the case with LIGGGHTS in cfg.out_dir/liggghts (or a temporary directory, removed
/// afterwards) and returns its result; progress comes from LIGGGHTS' thermo lines (about
/// every 0.01 s of simulated time while discharging). Throws ConfigError for what the deck
/// cannot express or a missing executable, std::runtime_error when LIGGGHTS fails.
CaseResult run_liggghts_case(const CaseConfig& cfg, const ProgressFn& progress = {});

}  // namespace dosekit::dem
