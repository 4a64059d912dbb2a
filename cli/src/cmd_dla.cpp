// `dosekit dla --xi XI --Q Q --a A --alpha ALPHA [--h 0.001] [--t T] [--json]`: discrete layer
// approach (eqs 3-7): emptying time of the layer that starts at xi; with --t its position,
// velocity and thickness at t, or `status` naming why not (e.g. "layer_exited").
#include <memory>
#include <optional>
#include <string>

#include "dosekit/cli/command.hpp"
#include "dosekit/cli/models_report.hpp"
#include "dosekit/flight/dla.hpp"

namespace dosekit::cli {
namespace {

constexpr double kPi = 3.141592653589793;

struct DlaCmd {
  flight::DlaParams<double> p;
  std::optional<double> t;
  bool json = false;
};

int run_dla(const DlaCmd& o) {
  const auto c = flight::dla_configure(o.p);
  if (!c) {
    const char* why = flight::dla_domain_violation(o.p);
    model_error(c.error() == flight::Status::out_of_domain && why != nullptr
                    ? std::string(why) + " (the accepted domain, docs/models.md)"
                    : std::string("dla rejected --xi --Q --a --alpha --h"),
                c.error());
  }
  const auto te = flight::dla_empty_time(*c);
  if (!te) {
    model_error(
        "--h is too thick for --a at this --xi and --alpha: the layer cannot reach the slit",
        te.error());
  }
  Json out = Json::object();
  out["T_empty_s"] = *te;
  out["tan_alpha1"] = c->tan_a1;
  if (o.t) {
    out["t_s"] = *o.t;
    const auto s = flight::dla_state(*c, *o.t);
    if (s) {
      out["status"] = "ok";
      out["y_m"] = s->y_m;
      out["v_m_s"] = s->v_m_s;
      out["h1_m"] = s->h1_m;
    } else {
      out["status"] = flight::to_string(s.error());
    }
  }
  emit(out, o.json);
  return 0;
}

RunFn setup_dla(CLI::App& app) {
  auto o = std::make_shared<DlaCmd>();
  add_double(app, "--xi", o->p.xi_m, "start height of the layer above the slit (m)")
      ->required()
      ->check(check::positive());
  add_double(app, "--Q", o->p.Q_m2_s, "flow rate per metre of slit (m^2/s)")
      ->required()
      ->check(check::positive());
  add_double(app, "--a", o->p.a_m, "slit width (m)")->required()->check(check::positive());
  add_double(app, "--alpha", o->p.alpha_rad, "throat angle, below pi (rad)")
      ->required()
      ->check(check::in_range(0.0, kPi, true));
  add_double(app, "--h", o->p.h_m, "layer thickness (m)")->check(check::positive());
  add_double(app, "--t", o->t, "time: adds the layer's y, v and h1 at t (s)")
      ->check(check::non_negative());
  add_json_flag(app, o->json);
  app.footer(
      "DLA emptying time of the layer starting at height XI; with --t its position y,\n"
      "speed v and thickness h1 at that time (or a status naming why not).  docs/models.md");
  return [o] { return run_dla(*o); };
}

}  // namespace
DOSEKIT_COMMAND("dla", "Discrete layer approach: emptying time, layer position/velocity (eqs 3-7)",
                setup_dla);
}  // namespace dosekit::cli
