// DEM figures of the seed paper: Fig. 9 (emptying time against g), Fig. 10 (DEM flow rate
// against g beside Kirya and Beverloo) and Fig. 11 (discharge under lunar, then 2 g, gravity
// with cohesion). The case sizes are stated in the JSON and in docs/validation.md.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "dosekit/cli/command.hpp"
#include "dosekit/cli/figures.hpp"
#include "dosekit/cli/gnuplot.hpp"
#include "dosekit/dem/case/run.hpp"
#include "dosekit/dem/engine/gravity.hpp"
#include "dosekit/flight/beverloo.hpp"
#include "dosekit/flight/kirya.hpp"
#include "dosekit/flight/units.hpp"

namespace dosekit::cli {
namespace {

namespace fl = dosekit::flight;
using flight::kG0;

struct DemPlan {
  std::vector<double> g_over_g0;
  std::int64_t particles;
  double t_max_s;
};

// One bed is settled at g0 and discharged at every g level, so the levels differ by gravity
// alone (and the bed is settled once). docs/validation.md has the measured run times.
DemPlan plan(bool quick) {
  if (quick) return {{0.16, 0.38, 1.0, 2.0}, 600, 10.0};
  return {{0.16, 0.25, 0.38, 0.6, 1.0, 1.5, 2.0}, 2000, 20.0};
}

dem::CaseConfig base_case(const DemPlan& pl, int threads) {
  dem::CaseConfig c = dem::default_case("fig8");
  c.particles = pl.particles;
  c.t_max_s = pl.t_max_s;
  c.threads = threads > 0 ? threads : 1;
  c.seed = 1;
  return c;
}

std::vector<FigureInfo> gravity_sweep(const std::string& dir, bool quick, int threads, bool fig9,
                                      bool fig10) {
  const DemPlan pl = plan(quick);
  std::vector<std::vector<double>> rows;
  Json runs = Json::array();
  // g0 first: that case settles the bed the others start from.
  std::vector<double> order = {1.0};
  for (double x : pl.g_over_g0) {
    if (x != 1.0) order.push_back(x);
  }
  const std::string bed_dir = dir + "/fig9_fig10_bed";
  std::filesystem::create_directories(bed_dir);
  std::vector<std::pair<double, std::vector<double>>> by_g;
  for (std::size_t i = 0; i < order.size(); ++i) {
    dem::CaseConfig c = base_case(pl, threads);
    c.g_m_s2 = order[i] * kG0;
    if (i == 0)
      c.out_dir = bed_dir;  // writes bed.csv when settled
    else
      c.init_bed_csv = bed_dir + "/bed.csv";
    char label[96];
    std::snprintf(label, sizeof label, "figures: DEM fig8 case %zu/%zu, g = %.2f g0", i + 1,
                  order.size(), order[i]);
    progress(label);
    const dem::CaseResult r = dem::run_case(c, [&](double t, double m, std::size_t left) {
      char line[160];
      std::snprintf(line, sizeof line, "%s: t = %.2f s, out %.2f g, %zu left", label, t, m * 1e3,
                    left);
      progress(line);
    });
    bool measured = false;
    const double rho_b = dem_bulk_density(c.density_kg_m3, r.porosity, &measured);
    by_g.push_back(
        {order[i],
         {c.g_m_s2, order[i], r.mass_rate_kg_s, r.mass_rate_ci95_kg_s, r.t_empty_s.value_or(NAN),
          fig8_kirya_mass_rate(c.g_m_s2, c.diameter_m, c.friction, rho_b, c.orifice_m),
          fig8_beverloo_mass_rate(c.g_m_s2, c.diameter_m, rho_b, c.orifice_m),
          measured ? r.porosity : NAN, r.jammed ? 1.0 : 0.0}});
    Json j = Json::object();
    j["g_m_s2"] = c.g_m_s2;
    j["particles"] = r.particles;
    j["porosity"] = measured ? Json(r.porosity) : Json();
    j["bulk_density_kg_m3"] = rho_b;
    j["mass_rate_kg_s"] = r.mass_rate_kg_s;
    j["mass_rate_ci95_kg_s"] = r.mass_rate_ci95_kg_s;
    j["t_empty_s"] = opt_json(r.t_empty_s);
    j["jammed"] = r.jammed;
    j["stop_reason"] = dem::to_string(r.stop_reason);
    j["wall_s"] = r.wall_s;
    j["particle_steps_per_s"] = r.particle_steps_per_s;
    runs.push_back(j);
  }
  std::sort(by_g.begin(), by_g.end(),
            [](const auto& x, const auto& y) { return x.first < y.first; });
  for (auto& [g, row] : by_g) rows.push_back(std::move(row));
  // Guides through the g0 case: T ~ g^-1/2 (Beverloo) and T ~ g^-1 (the paper's reading), and
  // the log-log slopes of T_empty and of the rate against g.
  double t0 = NAN;
  for (const auto& r : rows) {
    if (r[1] == 1.0) t0 = r[4];
  }
  auto slope = [&](int col) {
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    int n = 0;
    for (const auto& r : rows) {
      if (!(r[col] > 0.0)) continue;
      const double x = std::log(r[1]), y = std::log(r[col]);
      sx += x, sy += y, sxx += x * x, sxy += x * y, ++n;
    }
    return n >= 2 ? (n * sxy - sx * sy) / (n * sxx - sx * sx) : NAN;
  };
  for (auto& r : rows) {
    r.push_back(t0 / std::sqrt(r[1]));
    r.push_back(t0 / r[1]);
  }
  const std::string csv = dir + "/fig9_fig10_dem.csv";
  write_csv(csv,
            "g_m_s2,g_over_g0,dem_mass_rate_kg_s,dem_mass_rate_ci95_kg_s,dem_t_empty_s,"
            "kirya_mass_rate_kg_s,beverloo_mass_rate_kg_s,porosity,jammed,t_empty_g_half_s,"
            "t_empty_g_one_s",
            rows);
  Json extra = Json::object();
  extra["scenario"] = "fig8";
  extra["particles_requested"] = pl.particles;
  extra["coarse_graining"] = "1 mm grains, kn = 1e4 N/m (Table 1: 100 um, 1e8 N/m)";
  extra["runs"] = runs;
  extra["t_empty_g_exponent"] = slope(4);
  extra["mass_rate_g_exponent"] = slope(2);
  std::vector<FigureInfo> out;
  if (fig9) {
    render_plot(
        {dir + "/fig9.png",
         "Fig. 9: DEM emptying time against gravity (fig8 hopper)",
         "g/g0",
         "T_empty (s)",
         true,
         true,
         "set key top right",
         {{csv, 2, 5, "DEM (dosekit)", "linespoints lw 2 pt 7"},
          {csv, 2, 10, "T(g0) (g/g0)^-1/2 (Beverloo)", "lines lw 2 dt 2"},
          {csv, 2, 11, "T(g0) (g/g0)^-1 (paper: inversely proportional)", "lines lw 1 dt 3"}}});
    out.push_back({"fig9", "DEM emptying time against g", {dir + "/fig9.png"}, {csv}, extra});
  }
  if (fig10) {
    render_plot({dir + "/fig10.png",
                 "Fig. 10: mass flow rate against gravity (fig8 hopper)",
                 "g/g0",
                 "mass flow rate (kg/s)",
                 true,
                 true,
                 "set key top left",
                 {{csv, 2, 3, "DEM (dosekit)", "linespoints lw 2 pt 7"},
                  {csv, 2, 6, "Kirya eq 18 x L", "lines lw 2"},
                  {csv, 2, 7, "Beverloo (square, C = 0.58, k = 1.5)", "lines lw 2 dt 2"}}});
    out.push_back({"fig10",
                   "DEM against Kirya and Beverloo flow rate against g",
                   {dir + "/fig10.png"},
                   {csv},
                   extra});
  }
  return out;
}

FigureInfo fig11(const std::string& dir, bool quick, int threads) {
  // Lunar gravity from the gate opening until t_switch, then 2 g0 (paper Fig. 11). Van der
  // Waals cohesion of Bond number kBondLunar at lunar g (pull-off of two mean grains / a mean
  // grain's weight; kBondLunar x 1.62 / 19.61 at 2 g0) over an outlet of kOrificeD grain
  // diameters: an arch that cohesion holds under lunar weight, and that 2 g0 breaks.
  constexpr double kBondLunar = 100.0, kOrificeD = 5.0;
  const DemPlan pl = plan(quick);
  dem::CaseConfig c = base_case(pl, threads);
  const double t_switch = quick ? 0.5 : 2.0;
  const std::string prof = dir + "/fig11_profile.csv";
  {
    std::ofstream f(prof);
    f << "t_s,g\n0," << dem::kLunarG_m_s2 << "\n"
      << t_switch << "," << dem::kLunarG_m_s2 << "\n"
      << t_switch + 0.05 << "," << 2.0 * kG0 << "\n"
      << t_switch + 100.0 << "," << 2.0 * kG0 << "\n";
  }
  c.g_profile_csv = prof;
  c.orifice_m = kOrificeD * c.diameter_m;
  c.cohesion_model = dem::CohesionModel::vdw;
  c.bond_lunar = kBondLunar;
  c.vdw_cutoff_m = 0.01 * c.diameter_m;
  c.jam_window_s = t_switch + 0.25;  // do not stop on the lunar blockage: wait for 2 g
  c.t_max_s = t_switch + (quick ? 1.0 : 3.0);
  // Frames every 25 ms (removed after use): the arch just before the switch, the bed at the end.
  const std::string frames = dir + "/fig11_frames";
  std::filesystem::remove_all(frames);
  c.out_dir = frames;
  const double dt = dem::step_limits(c).dt_auto_s;
  c.vtk_every = std::max<std::int64_t>(1, std::llround(0.025 / dt));
  progress("figures: DEM fig11 (lunar, then 2 g, cohesion)");
  const dem::CaseResult r = dem::run_case(c, [&](double t, double m, std::size_t left) {
    char line[160];
    std::snprintf(line, sizeof line, "figures: DEM fig11: t = %.2f s, out %.2f g, %zu left", t,
                  m * 1e3, left);
    progress(line);
  });
  // The mass curve on a 10 ms grid from the gate opening to the last discharge (at least to
  // just past the switch), with the profile's g at each time.
  const dem::GravityProfile g_of_t = dem::GravityProfile::from_csv(prof);
  const double t_last = r.discharge.empty() ? 0.0 : r.discharge.back().first;
  const double t_end = std::max(t_last + 0.01, t_switch + 0.1);  // the last discharge inside
  std::vector<std::vector<double>> rows;
  std::size_t k = 0;
  double mass = 0.0, mass_at_switch = 0.0;
  for (int step = 0; 0.01 * step <= t_end + 1e-9; ++step) {
    const double t = 0.01 * step;
    while (k < r.discharge.size() && r.discharge[k].first <= t) mass = r.discharge[k++].second;
    if (t <= t_switch) mass_at_switch = mass;
    rows.push_back({t, dem::norm(g_of_t.at(t)), mass});
  }
  const std::string csv = dir + "/fig11.csv";
  write_csv(csv, "t_s,g_m_s2,mass_kg", rows);
  // The last frame before the switch (the arch under lunar g) and the last one (what 2 g0 left).
  std::string before, last;
  double t_before = -1.0, t_last_frame = -1.0;
  for (const auto& entry : std::filesystem::directory_iterator(frames + "/vtk")) {
    const std::string name = entry.path().filename().string();  // grains_<step>.vtk
    const double t = std::stod(name.substr(7, name.size() - 11)) * r.dt_s - r.settle_time_s;
    if (t < t_switch && t > t_before) t_before = t, before = entry.path().string();
    if (t > t_last_frame) t_last_frame = t, last = entry.path().string();
  }
  if (before.empty()) throw std::runtime_error("fig11: no frame before the switch");
  const OutletArch arch = find_outlet_arch(read_vtk_frame(before), c.orifice_m, c.diameter_m);
  std::vector<std::vector<double>> arch_rows;
  for (const auto& q : arch.layer) arch_rows.push_back({q.x, q.y, q.z, q.r, q.speed});
  const std::string arch_csv = dir + "/fig11_arch.csv";
  write_csv(arch_csv, "x_m,y_m,z_m,r_m,speed_m_s", arch_rows);
  // Where the grains left at the end sit: the second stage (0 < z < h_s), the first (h_s .. 2 h_s)
  // or the box above.
  std::size_t held[3] = {0, 0, 0};
  for (const auto& q : read_vtk_frame(last)) {
    if (q.z < -q.r) continue;
    held[q.z < c.stage_height_m ? 0 : (q.z < 2.0 * c.stage_height_m ? 1 : 2)] += 1;
  }
  std::filesystem::remove_all(frames);
  char extra_cmd[128];
  std::snprintf(extra_cmd, sizeof extra_cmd,
                "set key top left\nset arrow from %g, graph 0 to %g, graph 1 nohead dt 3", t_switch,
                t_switch);
  char label[96];
  std::snprintf(label, sizeof label, "DEM (dosekit), Bo = %g at lunar g, outlet %g d", kBondLunar,
                kOrificeD);
  char arch_label[240];
  std::snprintf(arch_label, sizeof arch_label,
                "\nset label 1 \"held at t = %.3f s: %zu grains over the outlet, centres %.2f-%.2f "
                "mm above its plane\" at graph 0.03, graph 0.62",
                t_before, arch.grains, arch.z_centre_m * 1e3, arch.z_top_m * 1e3);
  std::string plot_extra = std::string(extra_cmd) + arch_label;
  render_plot({dir + "/fig11.png",
               "Fig. 11: mass discharged, lunar gravity then 2 g (cohesive)",
               "t after gate opening (s)",
               "discharged mass (kg)",
               false,
               false,
               plot_extra,
               {{csv, 1, 3, label, "lines lw 2"}}});
  Json extra = Json::object();
  extra["t_switch_s"] = t_switch;
  extra["cohesion_model"] = dem::to_string(c.cohesion_model);
  extra["orifice_m"] = c.orifice_m;
  extra["pull_off_n"] = r.pull_off_n;
  extra["bond_number"] = r.bond_number;
  extra["bond_lunar"] = kBondLunar;
  extra["bond_2g0"] = kBondLunar * dem::kLunarG_m_s2 / (2.0 * kG0);
  extra["mass_initial_kg"] = r.mass_initial_kg;
  extra["mass_at_switch_kg"] = mass_at_switch;
  extra["mass_discharged_kg"] = r.mass_discharged_kg;
  extra["stop_reason"] = dem::to_string(r.stop_reason);
  extra["particles"] = r.particles;
  Json a = Json::object();
  a["t_s"] = t_before;
  a["grains"] = arch.grains;
  a["z_bottom_m"] = arch.z_bottom_m;
  a["z_centre_min_m"] = arch.z_centre_m;
  a["z_top_m"] = arch.z_top_m;
  a["z_bottom_over_D"] = arch.z_bottom_m / c.orifice_m;
  a["speed_max_m_s"] = arch.speed_max_m_s;
  a["in"] = arch.z_top_m < c.stage_height_m ? "stage 2 (the outlet stage)" : "stage 1 or above";
  extra["arch"] = a;
  Json h = Json::object();
  h["t_s"] = t_last_frame;
  h["stage2"] = held[0];
  h["stage1"] = held[1];
  h["box"] = held[2];
  extra["held_at_end"] = h;
  return {"fig11",
          "DEM discharge under lunar, then 2 g gravity (cohesion)",
          {dir + "/fig11.png"},
          {csv, prof, arch_csv},
          extra};
}

}  // namespace

std::vector<FrameGrain> read_vtk_frame(const std::string& path) {
  std::ifstream in(path);
  std::string word;
  std::size_t n = 0;
  std::vector<FrameGrain> g;
  while (in >> word) {
    if (word == "POINTS") {
      in >> n >> word;
      g.resize(n);
      for (auto& q : g) in >> q.x >> q.y >> q.z;
    } else if (word == "radius") {
      in >> word >> word >> word;  // "double 1 LOOKUP_TABLE default"
      in >> word;
      for (auto& q : g) in >> q.r;
    } else if (word == "velocity") {
      in >> word;
      for (auto& q : g) {
        double vx = 0, vy = 0, vz = 0;
        in >> vx >> vy >> vz;
        q.speed = std::sqrt(vx * vx + vy * vy + vz * vz);
      }
    }
  }
  if (!in.eof() || g.empty()) throw std::runtime_error("cannot read the VTK frame " + path);
  return g;
}

OutletArch find_outlet_arch(const std::vector<FrameGrain>& frame, double orifice_m,
                            double d_mean_m) {
  OutletArch a;
  double z_min = 1e30;
  for (const auto& q : frame) {
    if (std::abs(q.x) < 0.5 * orifice_m && std::abs(q.y) < 0.5 * orifice_m && q.z > -q.r)
      z_min = std::min(z_min, q.z);
  }
  if (z_min > 1e29) return a;
  a.z_centre_m = z_min;
  a.z_bottom_m = 1e30;
  for (const auto& q : frame) {
    if (std::abs(q.x) < 0.5 * orifice_m && std::abs(q.y) < 0.5 * orifice_m && q.z > -q.r &&
        q.z < z_min + d_mean_m) {
      a.layer.push_back(q);
      a.z_bottom_m = std::min(a.z_bottom_m, q.z - q.r);
      a.z_top_m = std::max(a.z_top_m, q.z);
      a.speed_max_m_s = std::max(a.speed_max_m_s, q.speed);
    }
  }
  a.grains = a.layer.size();
  return a;
}

double dem_bulk_density(double grain_density_kg_m3, double porosity, bool* measured) {
  const bool ok = porosity > 0.0 && porosity < 1.0;
  if (measured) *measured = ok;
  return grain_density_kg_m3 * (1.0 - (ok ? porosity : kTable1Porosity));
}

double kirya_slit_Q(double g, double mu, double a, double d) {
  fl::KiryaParams<double> p;
  p.g_m_s2 = g;
  p.mu = mu;
  p.a_m = a;
  p.d_m = d;
  auto f = fl::kirya_flow(p);
  if (!f) throw std::runtime_error(std::string("Kirya: ") + fl::to_string(f.error()));
  return f->Q_m2_s;
}

double fig8_kirya_mass_rate(double g, double d, double mu, double rho_b, double a) {
  return rho_b * kirya_slit_Q(g, mu, a, d) * a;
}

double fig8_beverloo_mass_rate(double g, double d, double rho_b, double D) {
  fl::BeverlooParams<double> p;
  p.g_m_s2 = g;
  p.D_m = D;
  p.d_m = d;
  p.shape = fl::OrificeShape::square;
  fl::Material<double> m;
  m.density_kg_m3 = rho_b;
  m.porosity = 0.0;  // rho_b given directly
  auto w = fl::beverloo_mass_rate(p, m);
  if (!w) throw std::runtime_error(std::string("Beverloo: ") + fl::to_string(w.error()));
  return *w;
}

std::vector<FigureInfo> dem_figures(const std::string& dir, bool quick, int threads,
                                    const std::function<bool(const std::string&)>& want) {
  std::vector<FigureInfo> out;
  if (want("fig9") || want("fig10")) {
    for (auto& f : gravity_sweep(dir, quick, threads, want("fig9"), want("fig10"))) {
      out.push_back(std::move(f));
    }
  }
  if (want("fig11")) out.push_back(fig11(dir, quick, threads));
  return out;
}

}  // namespace dosekit::cli
