// `dosekit kirya --g G --mu MU --a A --d D [--kappa 10] [--k2 1] [--length L] [--density 2900]
// [--porosity 0.36] [--json]`: Kirya's flow rate per metre of slit (eq 18) and its
// coefficients; with --length the rectangular-orifice volume and mass rates (docs/models.md).
#include <memory>
#include <string>

#include "dosekit/cli/command.hpp"
#include "dosekit/cli/models_report.hpp"
#include "dosekit/flight/kirya.hpp"

namespace dosekit::cli {
namespace {

struct KiryaCmd {
  double g = 0.0;
  ModelOptions model;
  bool json = false;
};

int run_kirya(const KiryaCmd& o) {
  const flight::KiryaParams<double> p = o.model.kirya(o.g);
  const flight::Material<double> m = o.model.material();
  const auto f = flight::kirya_flow(p);
  if (!f) {
    const char* why = flight::kirya_domain_violation(p);
    model_error(f.error() == flight::Status::out_of_domain && why != nullptr
                    ? std::string(why) + " (the accepted domain, docs/models.md)"
                    : std::string("kirya rejected --g --mu --a --d --kappa --k2"),
                f.error());
  }
  Json out = Json::object();
  out["Q_m2_s"] = f->Q_m2_s;
  out["K1"] = f->K1;
  out["chi"] = f->chi;
  out["zeta"] = f->zeta;
  out["h_c_m"] = f->h_c_m;
  if (o.model.length_m) {
    const auto r = flight::kirya_orifice_rate(p, *o.model.length_m, m);
    if (!r) {
      const auto rho_b = flight::bulk_density(m);
      const char* why =
          rho_b ? flight::kirya_orifice_domain_violation(*o.model.length_m, *rho_b) : nullptr;
      model_error(r.error() == flight::Status::out_of_domain && why != nullptr
                      ? std::string(why) + " (the accepted domain, docs/models.md)"
                      : std::string("kirya rejected --length --density --porosity"),
                  r.error());
    }
    out["length_m"] = *o.model.length_m;
    out["volume_rate_m3_s"] = r->volume_rate_m3_s;
    out["mass_rate_kg_s"] = r->mass_rate_kg_s;
  }
  emit(out, o.json);
  return 0;
}

RunFn setup_kirya(CLI::App& app) {
  auto o = std::make_shared<KiryaCmd>();
  add_double(app, "--g", o->g, "gravity along the hopper axis (m/s^2)")
      ->required()
      ->check(check::positive());
  o->model.add_kirya(app, true);
  o->model.add_length(app, "slit length L: adds the volume and mass rate of an a x L outlet (m)");
  o->model.add_material(app);
  add_json_flag(app, o->json);
  app.footer(
      "Kirya flow rate per metre of slit (eq 18, stable form), K1, chi, zeta, h_c; with\n"
      "--length also the volume and mass rate of an a x L outlet.  docs/models.md");
  return [o] { return run_kirya(*o); };
}

}  // namespace
DOSEKIT_COMMAND("kirya", "Kirya flow rate per slit length (eq 18), coefficients, orifice rates",
                setup_kirya);
}  // namespace dosekit::cli
