// The one list of CaseConfig fields (name, member) that TOML loading, text overrides, JSON
// sidecars and checkpoints all walk, so a new field cannot be forgotten by one of them.
#pragma once

#include <string>

#include "dosekit/dem/case/case_config.hpp"

namespace dosekit::dem {

template <class C, class F>
void visit_fields(C& c, F& f) {
  f("scenario", c.scenario);
  f("g_m_s2", c.g_m_s2);
  f("g_profile_csv", c.g_profile_csv);
  f("diameter_m", c.diameter_m);
  f("diameter_sd_rel", c.diameter_sd_rel);
  f("size_ratio", c.size_ratio);
  f("orifice_m", c.orifice_m);
  f("width_m", c.width_m);
  f("box_height_m", c.box_height_m);
  f("stage1_out_m", c.stage1_out_m);
  f("stage_height_m", c.stage_height_m);
  f("throat_angle_deg", c.throat_angle_deg);
  f("slot_thickness_m", c.slot_thickness_m);
  f("particles", c.particles);
  f("init_bed_csv", c.init_bed_csv);
  f("packing", c.packing);
  f("fill_friction", c.fill_friction);
  f("head_m", c.head_m);
  f("steady_ci_rel", c.steady_ci_rel);
  f("density_kg_m3", c.density_kg_m3);
  f("friction", c.friction);
  f("wall_friction", c.wall_friction);
  f("restitution", c.restitution);
  f("contact", c.contact);
  f("stiffness_n_m", c.stiffness_n_m);
  f("tangential_stiffness_ratio", c.tangential_stiffness_ratio);
  f("young_pa", c.young_pa);
  f("poisson", c.poisson);
  f("rolling_friction", c.rolling_friction);
  f("cohesion_model", c.cohesion_model);
  f("cohesion_energy_density_j_m3", c.cohesion_energy_density_j_m3);
  f("hamaker_j", c.hamaker_j);
  f("vdw_cutoff_m", c.vdw_cutoff_m);
  f("vdw_min_separation_m", c.vdw_min_separation_m);
  f("bond_lunar", c.bond_lunar);
  f("dt_s", c.dt_s);
  f("skin_rel", c.skin_rel);
  f("seed", c.seed);
  f("threads", c.threads);
  f("t_max_s", c.t_max_s);
  f("jam_window_s", c.jam_window_s);
  f("settle_t_max_s", c.settle_t_max_s);
  f("settle_ke_rel", c.settle_ke_rel);
  f("fit_lo", c.fit_lo);
  f("fit_hi", c.fit_hi);
  f("vtk_every", c.vtk_every);
  f("checkpoint_every", c.checkpoint_every);
  f("kill_after_steps", c.kill_after_steps);
  f("out_dir", c.out_dir);
  f("engine", c.engine);
  f("ranks", c.ranks);
  f("mpirun", c.mpirun);
}

/// %.17g (round-trip exact).
std::string format_double(double v);
/// %.6g: a number in a message.
std::string format_brief(double v);
/// `key=value` lines of every field (checkpoints), and back.
std::string config_to_text(const CaseConfig& cfg);
CaseConfig config_from_text(const std::string& text);

}  // namespace dosekit::dem
