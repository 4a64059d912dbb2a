// `dosekit figures`: regenerates the seed paper's figures as PNG (gnuplot) with the CSV behind
// each. Figs 2-5 (DLA) and 7 (Kirya) are analytical; 9-11 come from DEM runs (see
// dem_figures.cpp). docs/validation.md holds each figure against the paper's claim.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "dosekit/cli/command.hpp"
#include "dosekit/cli/figures.hpp"
#include "dosekit/cli/gnuplot.hpp"
#include "dosekit/flight/dla.hpp"
#include "dosekit/flight/units.hpp"

namespace dosekit::cli {
namespace {

namespace fl = dosekit::flight;
constexpr double kPi = 3.14159265358979323846;
using flight::kG0;

fl::DlaConfig<double> dla_config(double xi, double Q, double a, double alpha, double h) {
  fl::DlaParams<double> p;
  p.xi_m = xi;
  p.Q_m2_s = Q;
  p.a_m = a;
  p.alpha_rad = alpha;
  p.h_m = h;
  auto c = fl::dla_configure(p);
  if (!c) throw std::runtime_error(std::string("DLA configuration: ") + fl::to_string(c.error()));
  return *c;
}

double dla_t_empty(double xi, double Q, double a, double alpha, double h) {
  auto t = fl::dla_empty_time(dla_config(xi, Q, a, alpha, h));
  if (!t) throw std::runtime_error(std::string("DLA emptying time: ") + fl::to_string(t.error()));
  return *t;
}

// Paper defaults for the DLA figures: slit a = 0.1 m, alpha = pi/3, h = 1 mm.
constexpr double kA = 0.1, kAlpha = kPi / 3.0, kH = 0.001;
const std::vector<double> kFig2Q = {0.001, 0.002, 0.003, 0.005, 0.008};

FigureInfo fig2(const std::string& dir) {
  // Top-layer position y(t) for several Q, H = xi = 0.2 and 0.3 m.
  FigureInfo info{"fig2", "Top-layer position against time (DLA, eq 3)", {}, {}, Json()};
  PlotSpec plot{dir + "/fig2.png",
                "Fig. 2: top layer y(t), a = 0.1 m, alpha = pi/3",
                "t (s)",
                "y (m)",
                false,
                false,
                "set key outside right",
                {}};
  for (double H : {0.2, 0.3}) {
    for (double Q : kFig2Q) {
      const auto c = dla_config(H, Q, kA, kAlpha, kH);
      const double T = *fl::dla_empty_time(c);
      std::vector<std::vector<double>> rows;
      constexpr int kN = 200;
      for (int i = 0; i <= kN; ++i) {
        const double t = T * i / kN;
        auto s = fl::dla_state(c, t);
        if (!s) break;  // layer gone (the last point may round past the exit)
        rows.push_back({t, s->y_m});
      }
      if (rows.back()[0] < T) rows.push_back({T, 0.0});  // y(T_empty) = 0 by definition
      char name[64];
      std::snprintf(name, sizeof name, "fig2_H%.1f_Q%.3f.csv", H, Q);
      write_csv(dir + "/" + name, "t_s,y_m", rows);
      info.csv.push_back(dir + "/" + name);
      char title[64];
      std::snprintf(title, sizeof title, "H=%.1f m, Q=%.3f m^2/s", H, Q);
      plot.series.push_back(
          {dir + "/" + name, 1, 2, title, H < 0.25 ? "lines lw 2 dt 2" : "lines lw 2"});
    }
  }
  render_plot(plot);
  info.png.push_back(plot.png_path);
  return info;
}

FigureInfo fig3(const std::string& dir) {
  FigureInfo info{"fig3", "Emptying time against flow rate (DLA)", {}, {}, Json()};
  std::vector<std::vector<double>> rows;
  for (int i = 0; i <= 60; ++i) {
    const double Q = 0.0005 * std::pow(20.0, i / 60.0);  // 0.0005 .. 0.01 m^2/s
    rows.push_back({Q, dla_t_empty(0.2, Q, kA, kAlpha, kH), dla_t_empty(0.3, Q, kA, kAlpha, kH)});
  }
  const std::string csv = dir + "/fig3.csv";
  write_csv(csv, "Q_m2_s,T_empty_H0.2_s,T_empty_H0.3_s", rows);
  render_plot({dir + "/fig3.png",
               "Fig. 3: T_empty against Q (a = 0.1 m, alpha = pi/3)",
               "Q (m^2/s)",
               "T_empty (s)",
               false,
               false,
               "",
               {{csv, 1, 2, "H = 0.2 m"}, {csv, 1, 3, "H = 0.3 m"}}});
  info.csv = {csv};
  info.png = {dir + "/fig3.png"};
  return info;
}

FigureInfo fig4(const std::string& dir) {
  FigureInfo info{
      "fig4", "Emptying time against throat angle (DLA, Q = 0.003 m^2/s)", {}, {}, Json()};
  std::vector<std::vector<double>> rows;
  for (int i = 0; i <= 60; ++i) {
    const double alpha = kPi / 12.0 + (kPi * 2.0 / 3.0 - kPi / 12.0) * i / 60.0;
    rows.push_back(
        {alpha, dla_t_empty(0.2, 0.003, kA, alpha, kH), dla_t_empty(0.3, 0.003, kA, alpha, kH)});
  }
  const std::string csv = dir + "/fig4.csv";
  write_csv(csv, "alpha_rad,T_empty_H0.2_s,T_empty_H0.3_s", rows);
  render_plot({dir + "/fig4.png",
               "Fig. 4: T_empty against throat angle alpha (Q = 0.003 m^2/s)",
               "alpha (rad)",
               "T_empty (s)",
               false,
               false,
               "",
               {{csv, 1, 2, "H = 0.2 m"}, {csv, 1, 3, "H = 0.3 m"}}});
  info.csv = {csv};
  info.png = {dir + "/fig4.png"};
  return info;
}

FigureInfo fig5(const std::string& dir) {
  // Velocity of the layer that starts at xi = 0.3 m along its way down to the exit.
  FigureInfo info{"fig5", "Velocity inside the hopper (DLA eq 7, xi = 0.3 m)", {}, {}, Json()};
  const auto c = dla_config(0.3, 0.003, kA, kAlpha, kH);
  const double T = *fl::dla_empty_time(c);
  std::vector<std::vector<double>> rows;
  for (int i = 0; i <= 300; ++i) {
    auto s = fl::dla_state(c, T * i / 300.0);
    if (!s) break;
    rows.push_back({s->y_m, std::fabs(s->v_m_s), T * i / 300.0});
  }
  const std::string csv = dir + "/fig5.csv";
  write_csv(csv, "y_m,speed_m_s,t_s", rows);
  render_plot({dir + "/fig5.png",
               "Fig. 5: layer speed |v| against height y (Q = 0.003 m^2/s)",
               "y (m)",
               "|v| (m/s)",
               false,
               true,
               "",
               {{csv, 1, 2, "xi = 0.3 m, alpha = pi/3"}}});
  info.csv = {csv};
  info.png = {dir + "/fig5.png"};
  return info;
}

// The paper's Fig. 7 case: 10 mm opening, 100 um grains.
double kirya_Q(double g, double mu) {
  return kirya_slit_Q(g, mu, 0.010, 100e-6);
}

FigureInfo fig7(const std::string& dir) {
  FigureInfo info{
      "fig7", "Kirya Q/Q0 against g/g0, mu = 0.1-0.5, both normalisations", {}, {}, Json()};
  const std::vector<double> mus = {0.1, 0.2, 0.3, 0.4, 0.5};
  constexpr double kMu0 = 0.3;  // reference friction of normalisation B (middle of the family)
  std::vector<std::vector<double>> rows;
  for (int i = 0; i <= 36; ++i) {
    const double gr = 0.2 + 1.8 * i / 36.0;
    std::vector<double> row = {gr};
    for (double mu : mus) row.push_back(kirya_Q(gr * kG0, mu) / kirya_Q(kG0, mu));
    for (double mu : mus) row.push_back(kirya_Q(gr * kG0, mu) / kirya_Q(kG0, kMu0));
    rows.push_back(row);
  }
  const std::string csv = dir + "/fig7.csv";
  std::string header = "g_over_g0";
  for (double mu : mus) header += ",sameMu_mu" + std::to_string(mu).substr(0, 3);
  for (double mu : mus) header += ",refMu0.3_mu" + std::to_string(mu).substr(0, 3);
  write_csv(csv, header, rows);
  PlotSpec a{dir + "/fig7_same_mu.png",
             "Fig. 7 (A): Q(g,mu)/Q(g0,mu) - every mu on one curve, sqrt(g/g0)",
             "g/g0",
             "Q/Q0",
             false,
             false,
             "set key top left",
             {}};
  PlotSpec b{dir + "/fig7_ref_mu.png",
             "Fig. 7 (B): Q(g,mu)/Q(g0,mu0 = 0.3) - the fan of curves",
             "g/g0",
             "Q/Q0",
             false,
             false,
             "set key top left",
             {}};
  for (std::size_t k = 0; k < mus.size(); ++k) {
    const std::string t = "mu = " + std::to_string(mus[k]).substr(0, 3);
    a.series.push_back({csv, 1, static_cast<int>(2 + k), t, "lines lw 2"});
    b.series.push_back({csv, 1, static_cast<int>(2 + mus.size() + k), t, "lines lw 2"});
  }
  render_plot(a);
  render_plot(b);
  info.csv = {csv};
  info.png = {a.png_path, b.png_path};
  return info;
}

const std::vector<std::string> kFigureNames = {"fig2", "fig3", "fig4",  "fig5",
                                               "fig7", "fig9", "fig10", "fig11"};

struct FiguresCmd {
  std::string out = "out/figures";
  std::string only;
  std::int64_t threads = 0;
  bool quick = false;
  bool json = false;
};

/// --only fig7 or a comma list (fig9,fig10): each a figure this command makes.
CLI::Validator figure_list() {
  return {[](std::string& only) {
            for (std::size_t b = 0; !only.empty() && b <= only.size();) {
              const std::size_t e = std::min(only.find(',', b), only.size());
              const std::string name = only.substr(b, e - b);
              if (std::find(kFigureNames.begin(), kFigureNames.end(), name) == kFigureNames.end()) {
                return "no figure named '" + name +
                       "' (fig2, fig3, fig4, fig5, fig7, fig9, fig10, fig11)";
              }
              b = e + 1;
            }
            return std::string();
          },
          ""};
}

int run_figures(const FiguresCmd& o) {
  const bool json = o.json;
  const bool quick = o.quick;
  const std::string& dir = o.out;
  const std::string& only = o.only;
  const std::int64_t threads = o.threads;
  if (!gnuplot_available()) {
    throw std::runtime_error("gnuplot not found (Debian: apt-get install gnuplot-nox)");
  }
  std::set<std::string> picked;
  for (std::size_t b = 0; !only.empty() && b <= only.size();) {
    const std::size_t e = std::min(only.find(',', b), only.size());
    picked.insert(only.substr(b, e - b));
    b = e + 1;
  }
  std::filesystem::create_directories(dir);
  std::vector<FigureInfo> done;
  auto want = [&](const std::string& name) { return picked.empty() || picked.contains(name); };
  using Maker = FigureInfo (*)(const std::string&);
  const std::vector<std::pair<std::string, Maker>> analytical = {
      {"fig2", fig2}, {"fig3", fig3}, {"fig4", fig4}, {"fig5", fig5}, {"fig7", fig7}};
  for (const auto& [name, make] : analytical) {
    if (!want(name)) continue;
    progress("figures: " + name);
    done.push_back(make(dir));
  }
  for (auto& fig : dem_figures(dir, quick, static_cast<int>(threads), want)) {
    done.push_back(std::move(fig));
  }
  progress_done();
  Json out = Json::object();
  out["out_dir"] = dir;
  out["quick"] = quick;
  Json figs = Json::array();
  for (const auto& f : done) {
    Json files = Json::array();
    for (const auto& p : f.png) files.push_back(p);
    Json csvs = Json::array();
    for (const auto& p : f.csv) csvs.push_back(p);
    Json j = Json::object();
    j["name"] = f.name;
    j["what"] = f.what;
    j["png"] = files;
    j["csv"] = csvs;
    if (f.extra.is_object()) j["results"] = f.extra;
    figs.push_back(j);
  }
  out["figures"] = figs;
  emit(out, json);
  return 0;
}

RunFn setup_figures(CLI::App& app) {
  auto o = std::make_shared<FiguresCmd>();
  app.add_option("--out", o->out, "directory for the PNGs and CSVs")->capture_default_str();
  app.add_option("--only", o->only, "comma list of figures, e.g. fig7,fig9 (default: all)")
      ->check(figure_list());
  app.add_flag("--quick", o->quick, "small DEM cases: 600 grains, 4 gravity levels");
  add_int(app, "--threads", o->threads, "DEM threads (0: one)")->check(check::at_least(0));
  add_json_flag(app, o->json);
  app.footer(
      "The seed paper's figures as PNG + CSV (9-11 from DEM runs). Full set: 2000 grains,\n"
      "7 g levels (16 min on 2 cores, 25 min of CPU); --quick: 600 grains, 4 levels.\n"
      "docs/validation.md");
  return [o] { return run_figures(*o); };
}

}  // namespace

DOSEKIT_COMMAND("figures", "regenerate the seed paper's figures (PNG + CSV)", setup_figures);

}  // namespace dosekit::cli
