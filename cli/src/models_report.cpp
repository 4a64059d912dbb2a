// Model option reading and the demo table (see models_report.hpp).
#include "dosekit/cli/models_report.hpp"

#include <cstdio>

namespace dosekit::cli {

namespace fl = dosekit::flight;

void model_error(const std::string& what, fl::Status s) {
  throw UsageError(what + " (" + fl::to_string(s) + ")");
}

void ModelOptions::add_material(CLI::App& app) {
  add_double(app, "--density", density_kg_m3, "grain density (kg/m^3)")->check(check::positive());
  add_double(app, "--porosity", porosity, "bed porosity (-), bulk density = density (1 - porosity)")
      ->check(check::half_open(0.0, 1.0));
}

void ModelOptions::add_kirya(CLI::App& app, bool required) {
  CLI::Option* o = add_double(app, "--mu", mu, "inter-particle friction coefficient (-)");
  kirya_only.push_back(o->check(check::positive())->required(required));
  o = add_double(app, "--a", a_m, "slit width a (m)");
  kirya_only.push_back(o->check(check::positive())->required(required));
  add_double(app, "--d", d_m, "grain diameter d (m)")->check(check::positive())->required(required);
  kirya_only.push_back(
      add_double(app, "--kappa", kappa, "Kirya kappa (-)")->check(check::positive()));
  kirya_only.push_back(add_double(app, "--k2", k2, "Kirya k2 (-)")->check(check::positive()));
}

void ModelOptions::add_beverloo(CLI::App& app, bool required) {
  CLI::Option* o =
      add_double(app, "--D", D_m, "orifice size D: diameter, square side or slot width (m)");
  beverloo_only.push_back(o->check(check::positive())->required(required));
  if (app.get_option_no_throw("--d") == nullptr) {
    add_double(app, "--d", d_m, "grain diameter d (m)")
        ->check(check::positive())
        ->required(required);
  }
  beverloo_only.push_back(
      add_double(app, "--C", C, "Beverloo discharge coefficient C (-)")->check(check::positive()));
  beverloo_only.push_back(add_double(app, "--k", k, "Beverloo empty-annulus factor k (-)")
                              ->check(check::non_negative()));
  beverloo_only.push_back(app.add_option("--shape", shape, "orifice shape")
                              ->check(CLI::IsMember({"circle", "square", "slot"}))
                              ->capture_default_str());
}

void ModelOptions::add_length(CLI::App& app, const std::string& description) {
  add_double(app, "--length", length_m, description)->check(check::positive());
}

namespace {
double need(const std::optional<double>& v, const char* name, const char* model) {
  if (!v) throw UsageError(std::string(name) + " is required (" + model + ")");
  return *v;
}
}  // namespace

fl::Material<double> ModelOptions::material() const {
  fl::Material<double> m;
  m.density_kg_m3 = density_kg_m3;
  m.porosity = porosity;
  return m;
}

fl::KiryaParams<double> ModelOptions::kirya(double g_m_s2) const {
  fl::KiryaParams<double> p;
  p.g_m_s2 = g_m_s2;
  p.mu = need(mu, "--mu", "--model kirya");
  p.a_m = need(a_m, "--a", "--model kirya");
  p.d_m = need(d_m, "--d", "--model kirya");
  p.kappa = kappa;
  p.k2 = k2;
  if (!(p.d_m < p.a_m)) model_error("--d must be smaller than --a", fl::Status::out_of_domain);
  return p;
}

fl::BeverlooParams<double> ModelOptions::beverloo(double g_m_s2) const {
  fl::BeverlooParams<double> p;
  p.g_m_s2 = g_m_s2;
  p.D_m = need(D_m, "--D", "--model beverloo");
  p.d_m = need(d_m, "--d", "--model beverloo");
  p.C = C;
  p.k = k;
  p.shape = shape == "circle"
                ? fl::OrificeShape::circle
                : (shape == "square" ? fl::OrificeShape::square : fl::OrificeShape::slot);
  if (p.shape == fl::OrificeShape::slot) {
    if (!length_m) throw UsageError("--shape slot requires --length");
    p.length_m = *length_m;
  } else if (length_m) {
    throw UsageError("--length applies to --shape slot only");
  }
  if (!(p.D_m > p.k * p.d_m)) {
    model_error("--D must be larger than --k times --d", fl::Status::out_of_domain);
  }
  return p;
}

void ModelOptions::refuse_other_model(const std::string& model) const {
  const auto refuse = [](const std::vector<CLI::Option*>& opts, const char* owner) {
    for (const CLI::Option* o : opts) {
      if (o->count() > 0) throw UsageError(o->get_name() + " applies to --model " + owner);
    }
  };
  if (model != "kirya") refuse(kirya_only, "kirya");
  if (model != "beverloo") refuse(beverloo_only, "beverloo");
}

std::vector<std::pair<std::string, double>> default_bodies() {
  return {{"Earth", 9.81}, {"Mars", 3.71}, {"Moon", 1.62}};
}

std::vector<BodyRow> models_table(const DemoSettings& s,
                                  const std::vector<std::pair<std::string, double>>& bodies) {
  const fl::Material<double> m{s.density_kg_m3, s.porosity};
  std::vector<BodyRow> rows;
  for (const auto& [name, g] : bodies) {
    fl::KiryaParams<double> k;
    k.g_m_s2 = g;
    k.mu = s.mu;
    k.a_m = s.orifice_m;
    k.d_m = s.grain_m;
    const auto kf = fl::kirya_flow(k);
    const auto ko = fl::kirya_orifice_rate(k, s.orifice_m, m);
    if (!kf || !ko) model_error("demo: Kirya rejected the settings", kf ? ko.error() : kf.error());
    fl::BeverlooParams<double> b;
    b.g_m_s2 = g;
    b.D_m = s.orifice_m;
    b.d_m = s.grain_m;
    b.C = s.C;
    b.k = s.k;
    b.shape = fl::OrificeShape::square;
    const auto bw = fl::beverloo_mass_rate(b, m);
    if (!bw) model_error("demo: Beverloo rejected the settings", bw.error());
    const auto dc = fl::dla_configure(
        fl::DlaParams<double>{s.xi_m, kf->Q_m2_s, s.orifice_m, s.alpha_rad, s.h_m});
    if (!dc) model_error("demo: DLA rejected the settings", dc.error());
    const auto te = fl::dla_empty_time(*dc);
    if (!te) model_error("demo: DLA emptying time", te.error());
    rows.push_back({name, g, kf->Q_m2_s, ko->mass_rate_kg_s, *bw, *te});
  }
  return rows;
}

Json models_table_json(const DemoSettings& s, const std::vector<BodyRow>& rows) {
  Json settings = Json::object();
  settings["material"] = "sandstone simulant (Table 1)";
  settings["density_kg_m3"] = s.density_kg_m3;
  settings["porosity"] = s.porosity;
  settings["mu"] = s.mu;
  settings["orifice_m"] = s.orifice_m;
  settings["orifice"] = "square; Kirya as a slit of width a with length L = a (volume rate Q L)";
  settings["d_m"] = s.grain_m;
  settings["beverloo_C"] = s.C;
  settings["beverloo_k"] = s.k;
  settings["dla_xi_m"] = s.xi_m;
  settings["dla_alpha_rad"] = s.alpha_rad;
  settings["dla_h_m"] = s.h_m;
  settings["dla_Q"] = "Kirya Q at each gravity, slit a = orifice";
  Json bodies = Json::array();
  for (const BodyRow& r : rows) {
    Json b = Json::object();
    b["body"] = r.body;
    b["g_m_s2"] = r.g_m_s2;
    b["kirya_Q_m2_s"] = r.kirya_Q_m2_s;
    b["kirya_mass_rate_kg_s"] = r.kirya_mass_rate_kg_s;
    b["beverloo_mass_rate_kg_s"] = r.beverloo_mass_rate_kg_s;
    b["dla_T_empty_s"] = r.dla_T_empty_s;
    bodies.push_back(std::move(b));
  }
  Json out = Json::object();
  out["settings"] = settings;
  out["bodies"] = bodies;
  return out;
}

std::string models_table_text(const DemoSettings& s, const std::vector<BodyRow>& rows) {
  char buf[256];
  std::string out;
  std::snprintf(
      buf, sizeof buf,
      "Sandstone simulant (rho %.0f kg/m^3, porosity %.2f, mu %.2f), %.0f mm square orifice, "
      "d = %.1f mm\n",
      s.density_kg_m3, s.porosity, s.mu, s.orifice_m * 1e3, s.grain_m * 1e3);
  out += buf;
  std::snprintf(buf, sizeof buf,
                "DLA: layer at xi = %.0f mm, alpha = %.4g rad, h = %.1f mm, Q = Kirya Q\n\n",
                s.xi_m * 1e3, s.alpha_rad, s.h_m * 1e3);
  out += buf;
  out += "body     g (m/s^2)  Kirya Q (m^2/s)  Kirya (g/s)  Beverloo (g/s)  DLA T_empty (s)\n";
  for (const BodyRow& r : rows) {
    std::snprintf(buf, sizeof buf, "%-8s %9.2f  %15.4e  %11.3f  %14.3f  %15.3f\n", r.body.c_str(),
                  r.g_m_s2, r.kirya_Q_m2_s, r.kirya_mass_rate_kg_s * 1e3,
                  r.beverloo_mass_rate_kg_s * 1e3, r.dla_T_empty_s);
    out += buf;
  }
  return out;
}

}  // namespace dosekit::cli
