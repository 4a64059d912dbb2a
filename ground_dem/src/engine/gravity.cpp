#include "dosekit/dem/engine/gravity.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace dosekit::dem {

GravityProfile GravityProfile::constant(Vec3 g) { return from_table({0.0}, {g}); }

GravityProfile GravityProfile::from_table(std::vector<double> t, std::vector<Vec3> g) {
  if (t.empty() || t.size() != g.size()) throw std::invalid_argument("gravity table: empty or ragged");
  for (std::size_t k = 1; k < t.size(); ++k) {
    if (!(t[k] > t[k - 1])) throw std::invalid_argument("gravity table: times must increase");
  }
  GravityProfile p;
  p.m_t = std::move(t);
  p.m_g = std::move(g);
  return p;
}

GravityProfile GravityProfile::from_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open gravity profile '" + path + "'");
  std::string line;
  std::size_t line_no = 0;
  std::size_t columns = 0;
  std::vector<double> t;
  std::vector<Vec3> g;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) cells.push_back(cell);
    if (columns == 0) {
      if (cells.size() == 2 && cells[0] == "t_s" && cells[1] == "g") columns = 2;
      else if (cells.size() == 4 && cells[0] == "t_s" && cells[1] == "gx" && cells[2] == "gy" && cells[3] == "gz")
        columns = 4;
      else
        throw std::runtime_error(path + ":" + std::to_string(line_no) +
                                 ": header must be 't_s,g' or 't_s,gx,gy,gz'");
      continue;
    }
    if (cells.size() != columns) {
      throw std::runtime_error(path + ":" + std::to_string(line_no) + ": expected " +
                               std::to_string(columns) + " columns");
    }
    std::vector<double> v;
    for (const auto& c : cells) {
      char* end = nullptr;
      const double d = std::strtod(c.c_str(), &end);
      if (c.empty() || end != c.c_str() + c.size() || !std::isfinite(d)) {
        throw std::runtime_error(path + ":" + std::to_string(line_no) + ": not a number '" + c + "'");
      }
      v.push_back(d);
    }
    if (!t.empty() && !(v[0] > t.back())) {
      throw std::runtime_error(path + ":" + std::to_string(line_no) + ": t_s must increase");
    }
    t.push_back(v[0]);
    g.push_back(columns == 2 ? Vec3{0.0, 0.0, -v[1]} : Vec3{v[1], v[2], v[3]});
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
