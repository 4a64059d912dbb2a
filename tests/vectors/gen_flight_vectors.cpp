// Generates tests/vectors/flight_vectors.hpp: inputs spanning the operating envelope and the
// expected outputs of the long double reference (reference.hpp, the paper's equations written
// literally), rounded to double. Usage: gen_flight_vectors OUT.hpp (or stdout without OUT).
// Inputs are drawn by a fixed LCG and rounded to 6 significant digits, so the file is the same
// on every host. The per-scalar tolerances below are the bounds the vectors are checked to.
#include <cinttypes>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "dosekit/flight/units.hpp"

#include "reference.hpp"

namespace {

using dosekit::ref::ld;

struct Tol {
  double float_rel, double_rel, fix64_rel;
};
// Relative tolerances (DLA y: relative to the layer's start height xi). Measured worst errors
// over the envelope are in docs/models.md; these keep a margin above them.
constexpr Tol kKiryaTol{1e-6, 1e-12, 1e-4};
constexpr Tol kBeverlooTol{1e-6, 1e-12, 1e-4};
constexpr Tol kDlaTol{5e-5, 1e-12, 1e-4};
constexpr Tol kDoseTol{2e-6, 1e-12, 1e-4};

struct Lcg {
  std::uint64_t s = 0x2545F4914F6CDD1DULL;
  double next() {
    s = s * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(s >> 11) * (1.0 / 9007199254740992.0);
  }
};

double round6(double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", x);
  return std::strtod(buf, nullptr);
}
double log_uniform(Lcg& r, double lo, double hi) {
  return round6(std::exp(std::log(lo) + r.next() * (std::log(hi) - std::log(lo))));
}
double uniform(Lcg& r, double lo, double hi) {
  return round6(lo + r.next() * (hi - lo));
}

std::string num(ld x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", static_cast<double>(x));
  return buf;
}
std::string tol(const char* name, const Tol& t) {
  return "inline constexpr Tolerance " + std::string(name) + "{" + num(t.float_rel) + ", " +
         num(t.double_rel) + ", " + num(t.fix64_rel) + "};\n";
}

using dosekit::flight::kG0;

void kirya(std::string& out) {
  Lcg r;
  r.s ^= 1;
  std::vector<std::string> rows;
  // Corners and the removable singularity of eq 18 (K1 = chi' at mu ~ 0.6780), then random.
  std::vector<std::vector<double>> in = {
      {0.05 * kG0, 0.05, 0.002, 1e-5},    {3 * kG0, 1.2, 0.1, 0.003}, {9.81, 0.6, 0.01, 0.001},
      {1.62, 0.678, 0.01, 1e-4},          {3.71, 0.6771, 0.01, 1e-4}, {3.71, 0.6791, 0.01, 1e-4},
      {0.05 * kG0, 1.2, 0.002, 0.000666}, {3 * kG0, 0.05, 0.1, 1e-5},
  };
  while (in.size() < 32) {
    const double a = log_uniform(r, 0.002, 0.1);
    const double d = log_uniform(r, 1e-5, std::fmin(0.003, 0.333 * a));  // a >= 3 d (domain.hpp)
    in.push_back({uniform(r, 0.05 * kG0, 3 * kG0), uniform(r, 0.05, 1.2), a, d});
  }
  for (std::size_t i = 0; i < in.size(); ++i) {
    const double g = in[i][0], mu = in[i][1], a = in[i][2], d = in[i][3];
    const double kappa = 10.0, k2 = 1.0;
    // x sweeps the exit: centre, edges and interior points.
    const double frac[] = {0.0, 0.5, -0.5, 0.25, -0.37, 0.49, 0.1, -0.2};
    const double x = frac[i % 8] * a;  // exact for +-a/2: the edges stay in the domain
    rows.push_back("    {" + num(g) + ", " + num(mu) + ", " + num(a) + ", " + num(d) + ", " +
                   num(kappa) + ", " + num(k2) + ", " + num(x) + ", " +
                   num(dosekit::ref::kirya_K1(mu)) + ", " + num(dosekit::ref::kirya_chi(mu)) +
                   ", " + num(dosekit::ref::kirya_zeta(mu, a, d, kappa, k2)) + ", " +
                   num(dosekit::ref::kirya_h_c(mu, a)) + ", " +
                   num(dosekit::ref::kirya_Q(g, mu, a, d, kappa, k2)) + ", " +
                   num(dosekit::ref::kirya_v_e(g, mu, a, d, kappa, k2, x)) + "},\n");
  }
  out += tol("kKiryaTolerance", kKiryaTol);
  out += "inline constexpr KiryaVector kKiryaVectors[] = {\n";
  for (const auto& s : rows) out += s;
  out += "};\n\n";
}

void beverloo(std::string& out) {
  Lcg r;
  r.s ^= 2;
  out += tol("kBeverlooTolerance", kBeverlooTol);
  out += "inline constexpr BeverlooVector kBeverlooVectors[] = {\n";
  for (int i = 0; i < 30; ++i) {
    const double D = log_uniform(r, 0.002, 0.1);
    const double k = i % 5 == 4 ? uniform(r, 0.8, 2.5) : 1.5;
    const double d = log_uniform(r, 1e-5, std::fmin(0.003, D / (2.0 * k)));
    const double g = i == 0 ? 0.05 * kG0 : (i == 1 ? 3 * kG0 : uniform(r, 0.05 * kG0, 3 * kG0));
    const double C = i % 7 == 6 ? uniform(r, 0.5, 0.7) : 0.58;
    const int shape = i % 3;
    const double L = shape == 2 ? log_uniform(r, 0.005, 0.1) : 0.0;
    const double density = i % 4 == 3 ? uniform(r, 1500, 3500) : 2900.0;
    const double porosity = i % 4 == 3 ? uniform(r, 0.3, 0.5) : 0.36;
    out += "    {" + num(g) + ", " + num(D) + ", " + num(d) + ", " + num(C) + ", " + num(k) + ", " +
           std::to_string(shape) + ", " + num(L) + ", " + num(density) + ", " + num(porosity) +
           ", " + num(dosekit::ref::beverloo_W(g, D, d, C, k, shape, L, density, porosity)) +
           "},\n";
  }
  out += "};\n\n";
}

void dla(std::string& out) {
  Lcg r;
  r.s ^= 3;
  out += tol("kDlaTolerance", kDlaTol);
  out += "inline constexpr DlaVector kDlaVectors[] = {\n";
  const double pi = 3.14159265358979323846;
  int made = 0;
  int domain_cases = 0;
  // Fractions of T_empty at which the state is evaluated (1.2: the layer has exited).
  const double frac[] = {0.0, 0.3, 0.7, 0.95, 0.999, 1.2};
  while (made < 36) {
    double xi, Q, a, alpha, h;
    if (made == 0) {  // the paper's case 2 (Figs. 2-5): xi 0.3, a 0.1, alpha pi/3, h 1 mm
      xi = 0.3, Q = 0.003, a = 0.1, alpha = round6(pi / 3), h = 0.001;
    } else {
      xi = uniform(r, 0.02, 0.3);
      Q = log_uniform(r, 1e-4, 0.01);
      a = log_uniform(r, 0.002, 0.1);
      alpha = uniform(r, pi / 6, 2 * pi / 3);
      h = 0.001;
    }
    ld t_empty = 0;
    const bool reachable = dosekit::ref::dla_empty_time_by_bisection(xi, Q, a, alpha, h, t_empty);
    if (!reachable) {
      if (domain_cases >= 2) continue;  // keep two cases whose layer cannot reach the slit
      ++domain_cases;
    }
    const double t = reachable ? round6(frac[made % 6] * static_cast<double>(t_empty))
                               : round6(0.1 * xi / Q * xi);
    const dosekit::ref::DlaRef s = dosekit::ref::dla_literal(xi, Q, a, alpha, h, t);
    const int st = s.status == dosekit::ref::RefStatus::ok ? 0 : 3;
    out += "    {" + num(xi) + ", " + num(Q) + ", " + num(a) + ", " + num(alpha) + ", " + num(h) +
           ", " + num(t) + ", " + std::to_string(st) + ", " + num(s.y) + ", " + num(s.v) + ", " +
           num(s.h1) + ", " + std::to_string(reachable ? 0 : 2) + ", " +
           num(reachable ? t_empty : 0.0L) + "},\n";
    ++made;
  }
  out += "};\n\n";
}

void dose(std::string& out) {
  Lcg r;
  r.s ^= 4;
  out += tol("kDoseTolerance", kDoseTol);
  out += "inline constexpr DoseVector kDoseVectors[] = {\n";
  for (int i = 0; i < 24; ++i) {
    const int n = 1 + i % 4;
    double ts[4] = {0, 0, 0, 0};
    double gs[4] = {0, 0, 0, 0};
    double t = uniform(r, -5, 5);
    for (int j = 0; j < n; ++j) {
      ts[j] = t;
      // Every 6th profile has a zero-g stretch (parabolic flight at 0 g).
      gs[j] = (i % 6 == 5 && j == 1) ? 0.0 : uniform(r, 0.05 * kG0, 3 * kG0);
      t = round6(t + uniform(r, 0.5, 20));
    }
    const double g_ref = i % 2 == 0 ? 9.81 : uniform(r, 1.0, 20.0);
    const double rate = log_uniform(r, 1e-4, 1e-2);
    const double t_start = round6(ts[0] + uniform(r, -2, 0.8 * (ts[n - 1] - ts[0]) + 1));
    // Mass: up to ~1.5 profile lengths of flow at g_ref.
    const double mass = round6(rate * uniform(r, 0.05, 1.5) * (ts[n - 1] - ts[0] + 5));
    ld t_done = 0;
    const bool ok =
        dosekit::ref::dose_time_by_bisection(ts, gs, n, rate, g_ref, mass, t_start, t_done);
    out += "    {" + num(g_ref) + ", " + num(rate) + ", " + std::to_string(n) + ", {";
    for (int j = 0; j < 4; ++j) out += num(ts[j]) + (j < 3 ? ", " : "}, {");
    for (int j = 0; j < 4; ++j) out += num(gs[j]) + (j < 3 ? ", " : "}, ");
    out += num(mass) + ", " + num(t_start) + ", " + std::to_string(ok ? 0 : 2) + ", " +
           num(ok ? t_done : 0.0L) + "},\n";
  }
  // A profile that ends at 0 g before the mass is delivered: never reached.
  out += "    {9.81, 0.001, 2, {0, 10, 0, 0}, {9.81, 0, 0, 0}, 1, 0, 2, 0},\n";
  out += "};\n\n";
}

}  // namespace

int main(int argc, char** argv) {
  std::string out =
      "// generated by tests/vectors/gen_flight_vectors.cpp, do not edit.\n"
      "// Inputs spanning the operating envelope (docs/models.md) and the expected outputs of the\n"
      "// long double reference of the paper's equations (tests/vectors/reference.hpp), rounded\n"
      "// to double. Plain constexpr data: usable on bare metal (no heap, no library calls).\n"
      "// clang-format off\n"
      "#pragma once\n\n"
      "namespace dosekit::vectors {\n\n"
      "/// Relative tolerance of each scalar type for one model.\n"
      "struct Tolerance {\n  double float_rel;\n  double double_rel;\n  double fix64_rel;\n};\n\n"
      "/// Status codes are dosekit::flight::Status values: 0 ok, 2 out_of_domain, 3 "
      "layer_exited.\n"
      "struct KiryaVector {\n"
      "  double g_m_s2, mu, a_m, d_m, kappa, k2, x_m;       // inputs\n"
      "  double K1, chi, zeta, h_c_m, Q_m2_s, v_e_m_s;      // expected (v_e at x_m)\n};\n"
      "struct BeverlooVector {\n"
      "  double g_m_s2, D_m, d_m, C, k;\n"
      "  int shape;  // 0 circle, 1 square, 2 slot (dosekit::flight::OrificeShape)\n"
      "  double length_m, density_kg_m3, porosity;\n"
      "  double mass_rate_kg_s;  // expected\n};\n"
      "struct DlaVector {\n"
      "  double xi_m, Q_m2_s, a_m, alpha_rad, h_m, t_s;  // inputs\n"
      "  int status;                 // expected status of the state at t_s (0 or 3)\n"
      "  double y_m, v_m_s, h1_m;    // expected when status == 0 (y error relative to xi)\n"
      "  int empty_status;           // 0, or 2 when the layer cannot reach the slit\n"
      "  double T_empty_s;           // expected when empty_status == 0\n};\n"
      "struct DoseVector {\n"
      "  double g_ref_m_s2, rate_ref_kg_s;  // rate = rate_ref sqrt(g / g_ref)\n"
      "  int n;                             // profile points used\n"
      "  double t_s[4], g_m_s2[4];          // piecewise-linear g(t), held outside\n"
      "  double mass_kg, t_start_s;\n"
      "  int status;                        // 0, or 2 (never delivered)\n"
      "  double t_done_s;                   // expected when status == 0\n};\n\n";
  kirya(out);
  beverloo(out);
  dla(out);
  dose(out);
  out += "}  // namespace dosekit::vectors\n";
  if (argc > 1) {
    FILE* f = std::fopen(argv[1], "wb");
    if (f == nullptr) {
      std::fprintf(stderr, "gen_flight_vectors: cannot write %s\n", argv[1]);
      return 1;
    }
    std::fputs(out.c_str(), f);
    std::fclose(f);
  } else {
    std::fputs(out.c_str(), stdout);
  }
  return 0;
}
