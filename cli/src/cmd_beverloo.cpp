// `dosekit beverloo --g G --D D --d d [--C 0.58] [--k 1.5] [--shape circle|square|slot]
// [--length L] [--density 2900] [--porosity 0.36] [--json]`: Beverloo mass discharge rate.
#include <memory>
#include <string>

#include "dosekit/cli/command.hpp"
#include "dosekit/cli/models_report.hpp"
#include "dosekit/flight/beverloo.hpp"

namespace dosekit::cli {
namespace {

struct BeverlooCmd {
  double g = 0.0;
  ModelOptions model;
  bool json = false;
};

int run_beverloo(const BeverlooCmd& o) {
  const flight::BeverlooParams<double> p = o.model.beverloo(o.g);
  const flight::Material<double> m = o.model.material();
  const auto w = flight::beverloo_mass_rate(p, m);
  if (!w) {
    const auto rho_b = flight::bulk_density(m);
    const char* why = rho_b ? flight::beverloo_domain_violation(p, *rho_b) : nullptr;
    model_error(w.error() == flight::Status::out_of_domain && why != nullptr
                    ? std::string(why) + " (the accepted domain, docs/models.md)"
                    : std::string("beverloo rejected --g --D --d --C --k --length"),
                w.error());
  }
  const char* shape = p.shape == flight::OrificeShape::circle
                          ? "circle"
                          : (p.shape == flight::OrificeShape::square ? "square" : "slot");
  Json out = Json::object();
  out["mass_rate_kg_s"] = *w;
  out["shape"] = shape;
  out["bulk_density_kg_m3"] = *flight::bulk_density(m);
  emit(out, o.json);
  return 0;
}

RunFn setup_beverloo(CLI::App& app) {
  auto o = std::make_shared<BeverlooCmd>();
  add_double(app, "--g", o->g, "gravity along the hopper axis (m/s^2)")
      ->required()
      ->check(check::positive());
  o->model.add_beverloo(app, true);
  o->model.add_length(app, "slot length L, --shape slot only (m)");
  o->model.add_material(app);
  add_json_flag(app, o->json);
  app.footer("Beverloo mass flow rate.  docs/models.md");
  return [o] { return run_beverloo(*o); };
}

}  // namespace
DOSEKIT_COMMAND("beverloo", "Beverloo mass discharge rate (circle, square, slot)", setup_beverloo);
}  // namespace dosekit::cli
