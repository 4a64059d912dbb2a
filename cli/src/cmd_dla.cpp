// `dosekit dla --xi XI --Q Q --a A --alpha ALPHA [--h 0.001] [--t T] [--json]`: discrete layer
// approach (eqs 3-7): emptying time of the layer that starts at xi; with --t its position,
// velocity and thickness at t, or `status` naming why not (e.g. "layer_exited").
#include "dosekit/cli/command.hpp"
#include "dosekit/cli/models_report.hpp"
#include "dosekit/flight/dla.hpp"

namespace dosekit::cli {
namespace {

int run_dla(const std::vector<std::string>& args) {
  Args a(args, {"json"});
  flight::DlaParams<double> p;
  p.xi_m = a.req_positive("xi");
  p.Q_m2_s = a.req_positive("Q");
  p.a_m = a.req_positive("a");
  p.alpha_rad = a.req_positive("alpha");
  p.h_m = a.get_positive("h", p.h_m);
  const auto t = a.opt_double("t");
  const bool json = a.flag("json");
  a.finish();
  if (!(p.alpha_rad < 3.141592653589793)) {
    model_error("--alpha must be below pi (radians)", flight::Status::out_of_domain);
  }
  if (t && *t < 0.0) throw UsageError("--t must be >= 0, got " + Json::number(*t));

  const auto c = flight::dla_configure(p);
  if (!c) model_error("dla rejected --xi --Q --a --alpha --h", c.error());
  const auto te = flight::dla_empty_time(*c);
  if (!te) {
    model_error(
        "--h is too thick for --a at this --xi and --alpha: the layer cannot reach the slit",
        te.error());
  }
  Json out = Json::object();
  out.set("T_empty_s", *te).set("tan_alpha1", c->tan_a1);
  if (t) {
    out.set("t_s", *t);
    const auto s = flight::dla_state(*c, *t);
    if (s) {
      out.set("status", "ok").set("y_m", s->y_m).set("v_m_s", s->v_m_s).set("h1_m", s->h1_m);
    } else {
      out.set("status", flight::to_string(s.error()));
    }
  }
  emit(out, json);
  return 0;
}

}  // namespace
DOSEKIT_COMMAND("dla", "Discrete layer approach: emptying time, layer position/velocity (eqs 3-7)",
                run_dla);
}  // namespace dosekit::cli
