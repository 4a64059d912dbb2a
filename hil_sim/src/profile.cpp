// Gravity profiles: CSV loading with line-numbered errors, and the built-in scenarios.
#include "dosekit/hil/profile.hpp"

#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

namespace dosekit::hil {
namespace {

// A piecewise-linear builder in (t, g axial) with constant lateral components.
class Builder {
 public:
  void point(double t, double g, double gx = 0.0, double gy = 0.0) {
    m_points.push_back({t, g, gx, gy});
  }
  std::vector<GravityPoint> take() { return std::move(m_points); }

 private:
  std::vector<GravityPoint> m_points;
};

// Novespace A300/A310-style parabola: 1 g, pull-up at 1.8 g (~20 s with its ramp), the
// low-g phase at `low_g0` (in g0) for `low_s`, pull-out at 1.8 g (~20 s), back to 1 g.
// Ramps of 3 s between levels.
std::vector<GravityPoint> parabola(double low_g0, double low_s) {
  Builder b;
  double t = 0.0;
  auto hold = [&](double g0, double dur) {
    b.point(t, g0 * kG0);
    t += dur;
    b.point(t, g0 * kG0);
  };
  hold(1.0, 20.0);
  t += 3.0;
  hold(1.8, 17.0);
  t += 3.0;
  hold(low_g0, low_s);
  t += 3.0;
  hold(1.8, 17.0);
  t += 3.0;
  hold(1.0, 20.0);
  return b.take();
}

// A surface stay with a tilted rover: axial = g cos(tilt), lateral = g sin(tilt). The tilt
// drifts slowly (tilt0 +- tilt_amp over 60 s) and the rover adds a vibration of
// `vib_m_s2` at `vib_hz` on the hopper axis. Sampled every 10 ms.
std::vector<GravityPoint> surface(double g, double tilt0_deg, double tilt_amp_deg, double vib_m_s2,
                                  double vib_hz, double duration_s) {
  Builder b;
  const double deg = std::numbers::pi / 180.0;
  const int n = static_cast<int>(std::lround(duration_s / 0.01));
  for (int i = 0; i <= n; ++i) {
    const double t = 0.01 * i;
    const double tilt =
        (tilt0_deg + tilt_amp_deg * std::sin(2.0 * std::numbers::pi * t / 60.0)) * deg;
    const double vib = vib_m_s2 * std::sin(2.0 * std::numbers::pi * vib_hz * t);
    b.point(t, g * std::cos(tilt) + vib, g * std::sin(tilt), 0.0);
  }
  return b.take();
}

}  // namespace

GravityProfile::GravityProfile(std::string name, std::vector<GravityPoint> points)
    : m_name(std::move(name)), m_points(std::move(points)) {
  if (m_points.size() < 2) throw ProfileError(m_name + ": a profile needs at least two points");
  for (std::size_t i = 0; i < m_points.size(); ++i) {
    const auto& p = m_points[i];
    if (!std::isfinite(p.t_s) || !std::isfinite(p.g_m_s2) || !std::isfinite(p.gx_m_s2) ||
        !std::isfinite(p.gy_m_s2)) {
      throw ProfileError(m_name + ": point " + std::to_string(i + 1) + " is not finite");
    }
    if (i > 0 && !(p.t_s > m_points[i - 1].t_s)) {
      throw ProfileError(m_name + ": point " + std::to_string(i + 1) + ": time not increasing");
    }
  }
}

GravityProfile GravityProfile::from_csv(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw ProfileError(path + ": cannot open");
  std::stringstream ss;
  ss << f.rdbuf();
  return from_csv_text(ss.str(), path);
}

GravityProfile GravityProfile::from_csv_text(const std::string& text, const std::string& origin) {
  std::vector<GravityPoint> points;
  const flight::ProfileCsvResult r =
      flight::read_profile_csv(text, [&points](const GravityPoint& p) {
        points.push_back(p);
        return flight::Status::ok;
      });
  if (!r.ok()) {
    char message[512];
    (void)flight::format_profile_csv_fault(r, origin, message);
    throw ProfileError(message);
  }
  if (points.size() < 2) {
    throw ProfileError(origin + ": a profile needs at least two data lines, got " +
                       std::to_string(points.size()));
  }
  return GravityProfile(origin, std::move(points));
}

const std::vector<std::string>& GravityProfile::builtin_names() {
  static const std::vector<std::string> names = {"parabolic-zero", "parabolic-moon",
                                                 "parabolic-mars", "mars-surface",
                                                 "moon-surface",   "fig11"};
  return names;
}

GravityProfile GravityProfile::builtin(const std::string& name) {
  if (name == "parabolic-zero") return GravityProfile(name, parabola(0.0, 22.0));
  if (name == "parabolic-moon") return GravityProfile(name, parabola(0.16, 25.0));
  if (name == "parabolic-mars") return GravityProfile(name, parabola(0.38, 32.0));
  if (name == "mars-surface")
    return GravityProfile(name, surface(3.721, 8.0, 4.0, 0.3, 4.0, 120.0));
  if (name == "moon-surface")
    return GravityProfile(name, surface(1.625, 5.0, 0.0, 0.0, 0.0, 120.0));
  if (name == "fig11") {
    // Fig. 11 of the seed paper: discharge under lunar gravity (1/6 g0), then a sudden rise
    // to 2 g0 that ejects what stayed blocked in the funnel.
    std::vector<GravityPoint> p = {{0.0, kG0 / 6.0, 0.0, 0.0},
                                   {30.0, kG0 / 6.0, 0.0, 0.0},
                                   {31.0, 2.0 * kG0, 0.0, 0.0},
                                   {60.0, 2.0 * kG0, 0.0, 0.0}};
    return GravityProfile(name, std::move(p));
  }
  std::string list;
  for (const auto& n : builtin_names()) list += (list.empty() ? "" : "|") + n;
  throw ProfileError("unknown profile '" + name + "' (built-ins: " + list + ")");
}

GravityPoint GravityProfile::at(double t_s) const {
  if (t_s <= m_points.front().t_s) return m_points.front();
  if (t_s >= m_points.back().t_s) return m_points.back();
  std::size_t i = m_hint < m_points.size() - 1 && m_points[m_hint].t_s <= t_s ? m_hint : 0;
  while (i + 1 < m_points.size() && m_points[i + 1].t_s < t_s) ++i;
  m_hint = i;
  const auto& a = m_points[i];
  const auto& b = m_points[i + 1];
  const double w = (t_s - a.t_s) / (b.t_s - a.t_s);
  auto lerp = [w](double x, double y) { return x + w * (y - x); };
  return {t_s, lerp(a.g_m_s2, b.g_m_s2), lerp(a.gx_m_s2, b.gx_m_s2), lerp(a.gy_m_s2, b.gy_m_s2)};
}

ScenarioDefaults scenario_defaults(const GravityProfile& profile) {
  const std::string& n = profile.name();
  // Targets put the end of the default dose where the scenario is interesting: inside the
  // low-g phase (moon, mars), in the pull-out after zero g, in the 2 g phase of Fig. 11.
  if (n == "parabolic-zero") return {76.0, "parabola, 22 s at 0 g; dose ends in the pull-out"};
  if (n == "parabolic-moon") return {60.0, "parabola, 25 s at 0.16 g; dose ends at lunar g"};
  if (n == "parabolic-mars") return {65.0, "parabola, 32 s at 0.38 g; dose ends at Martian g"};
  if (n == "mars-surface") return {70.0, "Mars 3.721 m/s^2, tilt 8+-4 deg, 0.3 m/s^2 at 4 Hz"};
  if (n == "moon-surface") return {70.0, "Moon 1.625 m/s^2, tilt 5 deg"};
  if (n == "fig11")
    return {45.0, "paper Fig. 11: 30 s at g0/6, then 2 g0, no vibrator; dose ends at 2 g0", false};
  return {profile.start_s() + 0.6 * profile.duration_s(), "CSV profile"};
}

}  // namespace dosekit::hil
