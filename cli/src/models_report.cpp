// Model option reading and the demo table (see models_report.hpp).
#include "dosekit/cli/models_report.hpp"

#include <cstdio>

namespace dosekit::cli {

namespace fl = dosekit::flight;

void model_error(const std::string& what, fl::Status s) {
  throw UsageError(what + " (" + fl::to_string(s) + ")");
}

fl::Material<double> read_material(Args& a) {
  fl::Material<double> m;
  m.density_kg_m3 = a.get_positive("density", m.density_kg_m3);
  m.porosity = a.get_double("porosity", m.porosity);
  if (!(m.porosity >= 0.0 && m.porosity < 1.0)) {
    throw UsageError("--porosity must be in [0, 1), got " + Json::number(m.porosity));
  }
  return m;
}

fl::KiryaParams<double> read_kirya(Args& a, double g_m_s2) {
  fl::KiryaParams<double> p;
  p.g_m_s2 = g_m_s2;
  p.mu = a.req_positive("mu");
  p.a_m = a.req_positive("a");
  p.d_m = a.req_positive("d");
  p.kappa = a.get_positive("kappa", p.kappa);
  p.k2 = a.get_positive("k2", p.k2);
  if (!(p.d_m < p.a_m)) model_error("--d must be smaller than --a", fl::Status::out_of_domain);
  return p;
}

fl::BeverlooParams<double> read_beverloo(Args& a, double g_m_s2) {
  fl::BeverlooParams<double> p;
  p.g_m_s2 = g_m_s2;
  p.D_m = a.req_positive("D");
  p.d_m = a.req_positive("d");
  p.C = a.get_positive("C", p.C);
  p.k = a.get_double("k", p.k);
  if (p.k < 0.0) throw UsageError("--k must be >= 0, got " + Json::number(p.k));
  const std::string shape = a.get_choice("shape", "circle", {"circle", "square", "slot"});
  p.shape = shape == "circle"
                ? fl::OrificeShape::circle
                : (shape == "square" ? fl::OrificeShape::square : fl::OrificeShape::slot);
  const auto length = a.opt_double("length");
  if (p.shape == fl::OrificeShape::slot) {
    if (!length) throw UsageError("--shape slot requires --length");
    if (!(*length > 0.0)) throw UsageError("--length must be > 0, got " + Json::number(*length));
    p.length_m = *length;
  } else if (length) {
    throw UsageError("--length applies to --shape slot only");
  }
  if (!(p.D_m > p.k * p.d_m)) {
    model_error("--D must be larger than --k times --d", fl::Status::out_of_domain);
  }
  return p;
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
  settings.set("material", "sandstone simulant (Table 1)")
      .set("density_kg_m3", s.density_kg_m3)
      .set("porosity", s.porosity)
      .set("mu", s.mu)
      .set("orifice_m", s.orifice_m)
      .set("orifice", "square; Kirya as a slit of width a with length L = a (volume rate Q L)")
      .set("d_m", s.grain_m)
      .set("beverloo_C", s.C)
      .set("beverloo_k", s.k)
      .set("dla_xi_m", s.xi_m)
      .set("dla_alpha_rad", s.alpha_rad)
      .set("dla_h_m", s.h_m)
      .set("dla_Q", "Kirya Q at each gravity, slit a = orifice");
  Json bodies = Json::array();
  for (const BodyRow& r : rows) {
    bodies.push(Json::object()
                    .set("body", r.body)
                    .set("g_m_s2", r.g_m_s2)
                    .set("kirya_Q_m2_s", r.kirya_Q_m2_s)
                    .set("kirya_mass_rate_kg_s", r.kirya_mass_rate_kg_s)
                    .set("beverloo_mass_rate_kg_s", r.beverloo_mass_rate_kg_s)
                    .set("dla_T_empty_s", r.dla_T_empty_s));
  }
  Json out = Json::object();
  out.set("settings", settings).set("bodies", bodies);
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
