// `dosekit kirya --g G --mu MU --a A --d D [--kappa 10] [--k2 1] [--length L] [--density 2900]
// [--porosity 0.36] [--json]`: Kirya's flow rate per metre of slit (eq 18) and its
// coefficients; with --length the rectangular-orifice volume and mass rates (docs/models.md).
#include "dosekit/cli/command.hpp"
#include "dosekit/cli/models_report.hpp"
#include "dosekit/flight/kirya.hpp"

namespace dosekit::cli {
namespace {

int run_kirya(const std::vector<std::string>& args) {
  Args a(args, {"json"});
  const double g = a.req_positive("g");
  const flight::KiryaParams<double> p = read_kirya(a, g);
  const auto length = a.opt_double("length");
  if (length && !(*length > 0.0))
    throw UsageError("--length must be > 0, got " + Json::number(*length));
  const flight::Material<double> m = read_material(a);
  const bool json = a.flag("json");
  a.finish();

  const auto f = flight::kirya_flow(p);
  if (!f) model_error("kirya rejected --g --mu --a --d --kappa --k2", f.error());
  Json out = Json::object();
  out.set("Q_m2_s", f->Q_m2_s)
      .set("K1", f->K1)
      .set("chi", f->chi)
      .set("zeta", f->zeta)
      .set("h_c_m", f->h_c_m);
  if (length) {
    const auto o = flight::kirya_orifice_rate(p, *length, m);
    if (!o) model_error("kirya rejected --length --density --porosity", o.error());
    out.set("length_m", *length)
        .set("volume_rate_m3_s", o->volume_rate_m3_s)
        .set("mass_rate_kg_s", o->mass_rate_kg_s);
  }
  emit(out, json);
  return 0;
}

}  // namespace
DOSEKIT_COMMAND("kirya", "Kirya flow rate per slit length (eq 18), coefficients, orifice rates",
                run_kirya);
}  // namespace dosekit::cli
