// `dosekit beverloo --g G --D D --d d [--C 0.58] [--k 1.5] [--shape circle|square|slot]
// [--length L] [--density 2900] [--porosity 0.36] [--json]`: Beverloo mass discharge rate.
#include "dosekit/cli/command.hpp"
#include "dosekit/cli/models_report.hpp"
#include "dosekit/flight/beverloo.hpp"

namespace dosekit::cli {
namespace {

int run_beverloo(const std::vector<std::string>& args) {
  Args a(args, {"json"});
  const double g = a.req_positive("g");
  const flight::BeverlooParams<double> p = read_beverloo(a, g);
  const flight::Material<double> m = read_material(a);
  const bool json = a.flag("json");
  a.finish();

  const auto w = flight::beverloo_mass_rate(p, m);
  if (!w) model_error("beverloo rejected --g --D --d --C --k --length", w.error());
  const char* shape = p.shape == flight::OrificeShape::circle
                          ? "circle"
                          : (p.shape == flight::OrificeShape::square ? "square" : "slot");
  Json out = Json::object();
  out.set("mass_rate_kg_s", *w)
      .set("shape", shape)
      .set("bulk_density_kg_m3", *flight::bulk_density(m));
  emit(out, json);
  return 0;
}

}  // namespace
DOSEKIT_COMMAND("beverloo", "Beverloo mass discharge rate (circle, square, slot)", run_beverloo);
}  // namespace dosekit::cli
