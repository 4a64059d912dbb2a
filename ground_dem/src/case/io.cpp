#include "dosekit/dem/case/io.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace dosekit::dem {

std::vector<Grain> read_bed_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open bed file '" + path + "'");
  std::string line;
  std::size_t line_no = 0;
  bool header = false;
  std::vector<Grain> bed;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    if (!header) {
      if (line != "x_m,y_m,z_m,d_m") {
        throw std::runtime_error(path + ":" + std::to_string(line_no) +
                                 ": header must be 'x_m,y_m,z_m,d_m'");
      }
      header = true;
      continue;
    }
    std::stringstream ss(line);
    std::string cell;
    double v[4];
    int k = 0;
    while (std::getline(ss, cell, ',')) {
      if (k == 4) break;
      char* end = nullptr;
      v[k] = std::strtod(cell.c_str(), &end);
      if (cell.empty() || end != cell.c_str() + cell.size() || !std::isfinite(v[k])) {
        throw std::runtime_error(path + ":" + std::to_string(line_no) + ": not a number '" + cell +
                                 "'");
      }
      ++k;
    }
    if (k != 4 || ss.rdbuf()->in_avail() > 0) {
      throw std::runtime_error(path + ":" + std::to_string(line_no) + ": expected 4 columns");
    }
    if (!(v[3] > 0.0))
      throw std::runtime_error(path + ":" + std::to_string(line_no) + ": d_m must be > 0");
    bed.push_back(Grain{v[0], v[1], v[2], v[3]});
  }
  if (bed.empty()) throw std::runtime_error(path + ": no grains");
  return bed;
}

void write_bed_csv(const std::string& path, const std::vector<Grain>& bed) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) throw std::runtime_error("cannot write '" + path + "'");
  std::fprintf(f, "x_m,y_m,z_m,d_m\n");
  for (const auto& g : bed) std::fprintf(f, "%.17g,%.17g,%.17g,%.17g\n", g.x, g.y, g.z, g.d);
  std::fclose(f);
}

void write_vtk(const std::string& path, const Particles& p) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) throw std::runtime_error("cannot write '" + path + "'");
  std::size_t n = 0;
  for (std::size_t i = 0; i < p.size(); ++i) n += p.active[i] ? 1U : 0U;
  std::fprintf(f, "# vtk DataFile Version 3.0\ndosekit dem grains\nASCII\nDATASET POLYDATA\n");
  std::fprintf(f, "POINTS %zu double\n", n);
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.active[i]) std::fprintf(f, "%.9g %.9g %.9g\n", p.x[i], p.y[i], p.z[i]);
  }
  std::fprintf(f, "VERTICES %zu %zu\n", n, 2 * n);
  for (std::size_t k = 0; k < n; ++k) std::fprintf(f, "1 %zu\n", k);
  std::fprintf(f, "POINT_DATA %zu\nSCALARS radius double 1\nLOOKUP_TABLE default\n", n);
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.active[i]) std::fprintf(f, "%.9g\n", p.r[i]);
  }
  std::fprintf(f, "SCALARS id unsigned_int 1\nLOOKUP_TABLE default\n");
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.active[i]) std::fprintf(f, "%u\n", p.id[i]);
  }
  std::fprintf(f, "VECTORS velocity double\n");
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.active[i]) std::fprintf(f, "%.9g %.9g %.9g\n", p.vx[i], p.vy[i], p.vz[i]);
  }
  std::fclose(f);
}

}  // namespace dosekit::dem
