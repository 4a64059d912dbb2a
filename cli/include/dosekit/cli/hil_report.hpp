// What a HIL replay reports: the JSON summary (`dosekit hil replay --json`) and the files of
// `--out DIR` (trace.csv, summary.json, PNGs). Shared by `hil replay` and `demo`.
#pragma once

#include <cstdint>
#include <string>

#include "dosekit/cli/json.hpp"
#include "dosekit/hil/replay.hpp"

namespace dosekit::cli {

/// The summary object of a finished replay. `plant_flow` names the plant's flow law
/// ("table" or "beverloo") as the user chose it.
Json hil_replay_json(const hil::ReplayConfig& cfg, const hil::ReplayResult& r,
                     const std::string& plant_flow);

/// Writes DIR/trace.csv, DIR/summary.json and, when gnuplot is there, DIR/{gravity,mass,flow,
/// time_to_dose,status}.png; each path written is pushed to `files`, each plot that could not
/// be drawn to `plot_errors`. Throws std::runtime_error when a file cannot be written.
void write_hil_outputs(const std::string& dir, const hil::ReplayResult& r, const Json& summary,
                       Json& files, Json& plot_errors);

}  // namespace dosekit::cli
