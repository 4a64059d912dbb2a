// `dosekit <command> --help`: the synopsis of each command and where its manual is.
// Kept beside the commands' contracts (DESIGN.md, docs/); a test checks every registered
// command has one.
#include "dosekit/cli/usage.hpp"

#include <map>

namespace dosekit::cli {

const char* command_usage(const std::string& name) {
  static const std::map<std::string, const char*> usage = {
      {"kirya",
       "dosekit kirya --g G --mu MU --a A --d D [--kappa 10] [--k2 1] [--length L]\n"
       "              [--density 2900] [--porosity 0.36] [--json]\n"
       "  Kirya flow rate per metre of slit (eq 18, stable form), K1, chi, zeta, h_c; with\n"
       "  --length also the volume and mass rate of an a x L outlet.  docs/models.md"},
      {"dla",
       "dosekit dla --xi XI --Q Q --a A --alpha ALPHA [--h 0.001] [--t T] [--json]\n"
       "  DLA emptying time of the layer starting at height XI; with --t its position y,\n"
       "  speed v and thickness h1 at that time (or a status naming why not).  docs/models.md"},
      {"beverloo",
       "dosekit beverloo --g G --D D --d d [--C 0.58] [--k 1.5] [--shape circle|square|slot]\n"
       "                 [--length L (slot)] [--density 2900] [--porosity 0.36] [--json]\n"
       "  Beverloo mass flow rate.  docs/models.md"},
      {"dose",
       "dosekit dose --mass M (--g G | --profile-csv P.csv) [--model kirya|beverloo]\n"
       "             [--t-start 0] [--length L] [model options as for kirya / beverloo] [--json]\n"
       "  Time at which M kg are delivered under constant g or a piecewise-linear g(t)\n"
       "  (CSV t_s,g_m_s2).  docs/models.md"},
      {"demo",
       "dosekit demo [--out out] [--particles 600] [--threads N] [--models-only] [--json]\n"
       "  Models at Earth/Mars/Moon, a small DEM reference case at the three gravities, an HIL\n"
       "  replay of parabolic-mars; report.md, CSVs and PNGs in --out.  docs/validation.md"},
      {"figures",
       "dosekit figures [--out out/figures] [--only fig2,fig3,fig4,fig5,fig7,fig9,fig10,fig11]\n"
       "                [--quick] [--threads N] [--json]\n"
       "  The seed paper's figures as PNG + CSV (9-11 from DEM runs). Full set: 2000 grains,\n"
       "  7 g levels (16 min on 2 cores, 25 min of CPU); --quick: 600 grains, 4 levels.\n"
       "  docs/validation.md"},
      {"estimate",
       "dosekit estimate --samples LOG.csv --target-mass M [--model kirya|beverloo|table]\n"
       "                 [--table T.csv] [model options as for kirya] [--out TRACE.csv] [--json]\n"
       "  The flight dose estimator over a recorded log (t_s,accel_m_s2,mass_kg,gate).\n"
       "  docs/estimator.md"},
      {"packet",
       "dosekit packet decode HEX [--json]\n"
       "dosekit packet encode --apid N --type tm|tc [--seq N] --data HEX [--json]\n"
       "  CCSDS Space Packet tool (see `dosekit packet decode --help`).  docs/estimator.md"},
      {"packet decode",
       "dosekit packet decode HEX [--json]\n"
       "  CCSDS Space Packet header fields and CRC check of a packet given as hex.\n"
       "  docs/estimator.md"},
      {"packet encode",
       "dosekit packet encode --apid N --type tm|tc [--seq N] [--seq-flags N] [--sec-hdr]\n"
       "                      --data HEX [--json]\n"
       "  A Space Packet with CRC-16 trailer, as hex.  docs/estimator.md"},
      {"table-header",
       "dosekit table-header TABLE.csv [--name NAME] > table.hpp\n"
       "  A ground table (g_m_s2, mass_rate_kg_s) as a flightlib header of constexpr arrays.\n"
       "  docs/estimator.md"},
      {"dem run",
       "dosekit dem run [--config CASE.toml] [--scenario fig8|slot|silo] [--g G] [--g-profile P.csv]\n"
       "                [--diameter D] [--orifice A] [--width W] [--particles N] [--friction MU]\n"
       "                [--restitution E] [--stiffness K] [--cohesion C] [--dt DT] [--seed S]\n"
       "                [--threads T] [--t-max T] [--init BED.csv] [--out DIR] [--vtk-every N]\n"
       "                [--checkpoint-every N] [--resume DIR] [--json]\n"
       "  One DEM hopper discharge: fill, settle, open, discharge, steady-rate fit.\n"
       "  docs/ground_dem.md"},
      {"dem sweep",
       "dosekit dem sweep [--config SWEEP.toml] [--scenario S] --g G1,G2,... --seeds K\n"
       "                  [--seed-base 1] [run options as for dem run] --db RESULTS.sqlite\n"
       "                  [--export TABLE.csv] [--export-only] [--beverloo-k 1.5] [--threads N]\n"
       "                  [--json]\n"
       "  A resumable gravity sweep into SQLite and its reference table (also under mpirun).\n"
       "  docs/tables.md"},
      {"hil replay",
       "dosekit hil replay (--profile NAME | --profile-csv P.csv) [--mode lockstep|realtime]\n"
       "                   [--seed 1] [--table T.csv] [--dose-mass M] [--drop P] [--duplicate P]\n"
       "                   [--reorder P] [--corrupt P] [--sensor-dropout P] [--sensor-spike P]\n"
       "                   [--flow-scale F] [--plant-flow table|beverloo] [--vibrator on|off]\n"
       "                   [--out DIR] [--json]\n"
       "  Replays a gravity profile (parabolic-zero, parabolic-moon, parabolic-mars,\n"
       "  mars-surface, moon-surface, fig11) through the plant and sensors against\n"
       "  dosekit-flight over UDP.  docs/hil.md"},
  };
  const auto it = usage.find(name);
  return it == usage.end() ? nullptr : it->second;
}

}  // namespace dosekit::cli
