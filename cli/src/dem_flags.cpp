// The one table of `dem run` / `dem sweep` run flags (dem_flags.hpp).
#include "dosekit/cli/dem_flags.hpp"

namespace dosekit::cli {

const std::vector<DemRunFlag>& dem_run_flags() {
  static const std::vector<DemRunFlag> m = {
      {"g", "g_m_s2", "gravity along the hopper axis (m/s^2)"},
      {"g-profile", "g_profile_csv", "gravity against time: CSV t_s,g_m_s2[,gx_m_s2,gy_m_s2]"},
      {"diameter", "diameter_m", "mean grain diameter (m)"},
      {"orifice", "orifice_m", "outlet width (m)"},
      {"width", "width_m", "box width (m)"},
      {"particles", "particles", "number of grains (0: as many as --head needs)"},
      {"head", "head_m",
       "constant head: every grain that leaves is put back above the bed, so the fill stays at "
       "least this high above the outlet (m; default: none, the bed drains)"},
      {"packing", "packing", "fill protocol: poured (default) or dense (porosity 0.36)"},
      {"fill-friction", "fill_friction",
       "dense packing: friction coefficient while the bed settles (-; default 0.05)"},
      {"steady-ci", "steady_ci_rel",
       "with --head: stop once the steady rate's 95 % interval is this fraction of it (0: at "
       "--t-max; default 0.02)"},
      {"box-height", "box_height_m", "height of the straight box above the converging part (m)"},
      {"friction", "friction", "grain-grain friction coefficient (-)"},
      {"wall-friction", "wall_friction", "grain-wall friction coefficient (-)"},
      {"restitution", "restitution", "normal restitution coefficient, 0..1 (-)"},
      {"stiffness", "stiffness_n_m", "normal contact stiffness, linear law (N/m)"},
      {"contact", "contact", "contact law: linear or hertz"},
      {"young", "young_pa", "Young's modulus, hertz law (Pa)"},
      {"cohesion-model", "cohesion_model", "cohesion law: none, sjkr (hertz only) or vdw"},
      {"cohesion-energy-density", "cohesion_energy_density_j_m3",
       "sjkr: cohesion energy density k_c (J/m^3)"},
      {"hamaker", "hamaker_j", "vdw: Hamaker constant (J)"},
      {"cutoff", "vdw_cutoff_m", "vdw: surface gap beyond which the force is zero (m)"},
      {"min-separation", "vdw_min_separation_m",
       "vdw: gap below which the force is held (m; default 4e-10)"},
      {"bond", "bond_lunar",
       "cohesion strength: pull-off of two mean grains = B x a mean grain's weight at 1.62 m/s^2"},
      {"cohesion", "cohesion_n", "removed (use --cohesion-model and --bond); 0 is accepted"},
      {"rolling-friction", "rolling_friction", "rolling friction coefficient (-)"},
      {"dt", "dt_s", "time step (s; default from the contact time)"},
      {"seed", "seed", "random seed of the fill"},
      {"threads", "threads", "worker threads"},
      {"t-max", "t_max_s", "longest discharge after the gate opens (s)"},
      {"jam-window", "jam_window_s", "no outflow for this long is a jam (s)"},
      {"throat-angle", "throat_angle_deg", "slot: full angle between the two wedge walls (deg)"},
      {"slot-thickness", "slot_thickness_m", "slot scenario: thickness of the slab (m)"},
      {"init", "init_bed_csv", "start from this settled bed (bed.csv) instead of filling"},
      {"out", "out_dir", "directory for discharge.csv, case.json, bed.csv, VTK"},
      {"vtk-every", "vtk_every", "write a VTK frame every N steps (0: none)"},
      {"checkpoint-every", "checkpoint_every", "write a checkpoint every N steps (0: none)"},
      {"kill-after-steps", "kill_after_steps", "test hook: stop as if killed after N steps"},
      {"density", "density_kg_m3", "grain density (kg/m^3)"},
      {"settle-t-max", "settle_t_max_s", "longest settling before the gate opens (s)"},
      {"engine", "engine", "DEM engine: native (OpenMP, one node) or liggghts (MPI)"},
      {"ranks", "ranks", "liggghts: MPI ranks (mpirun -np N)"},
      {"mpirun", "mpirun", "liggghts: the MPI launcher command that -np N follows"},
  };
  return m;
}

const char* dem_value_type(const std::string& field) {
  for (const char* text : {"g_profile_csv", "contact", "cohesion_model", "init_bed_csv", "out_dir",
                           "engine", "mpirun", "packing"}) {
    if (field == text) return "TEXT";
  }
  for (const char* count : {"particles", "seed", "threads", "vtk_every", "checkpoint_every",
                            "kill_after_steps", "ranks"}) {
    if (field == count) return "INT";
  }
  return "NUM";
}

}  // namespace dosekit::cli
