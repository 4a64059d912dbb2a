#include "dosekit/dem/engine/gravity.hpp"

#include "dosekit/flight/profile_csv.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace dosekit::dem {

GravityProfile GravityProfile::constant(Vec3 g) {
  return from_table({0.0}, {g});
}

GravityProfile GravityProfile::from_table(std::vector<double> t, std::vector<Vec3> g) {
  if (t.empty() || t.size() != g.size())
    throw std::invalid_argument("gravity table: empty or ragged");
  for (std::size_t k = 1; k < t.size(); ++k) {
    if (!(t[k] > t[k - 1])) throw std::invalid_argument("gravity table: times must increase");
  }
  GravityProfile p;
  p.m_t = std::move(t);
  p.m_g = std::move(g);
  return p;
}

GravityProfile GravityProfile::from_csv(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open gravity profile '" + path + "'");
  std::stringstream text;
  text << in.rdbuf();
  const std::string content = text.str();  // the result's views point into it
  std::vector<double> t;
  std::vector<Vec3> g;
  const flight::ProfileCsvResult r =
      flight::read_profile_csv(content, [&](const flight::GravityPoint& p) {
        t.push_back(p.t_s);
        g.push_back({p.gx_m_s2, p.gy_m_s2, -p.g_m_s2});  // z up the hopper axis
        return flight::Status::ok;
      });
  if (!r.ok()) {
    char message[512];
    (void)flight::format_profile_csv_fault(r, path, message);
    throw std::runtime_error(message);
  }
  if (t.empty()) throw std::runtime_error(path + ": no data rows");
  return from_table(std::move(t), std::move(g));
}

Vec3 GravityProfile::at(double t_s) const {
  if (m_t.size() == 1 || t_s <= m_t.front()) return m_g.front();
  if (t_s >= m_t.back()) return m_g.back();
  const auto it = std::upper_bound(m_t.begin(), m_t.end(), t_s);
  const std::size_t k = static_cast<std::size_t>(it - m_t.begin());
  const double s = (t_s - m_t[k - 1]) / (m_t[k] - m_t[k - 1]);
  return m_g[k - 1] + s * (m_g[k] - m_g[k - 1]);
}

double GravityProfile::max_magnitude() const {
  double m = 0.0;
  for (const auto& g : m_g) m = std::max(m, norm(g));
  return m;
}

}  // namespace dosekit::dem
