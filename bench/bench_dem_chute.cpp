// The LAMMPS `chute` benchmark (LAMMPS bench/in.chute) set up in dosekit's DEM engine:
// particle-steps per second on 1 and 2 threads.
//
// What is the same as LAMMPS's input: 32,000 monodisperse spheres, d = 1, density 1 (LJ-like
// units: m = pi/6), a frozen rough base (`fix freeze`, base-base pairs not listed), periodic
// along x and y (`boundary p p fs`), gravity 1 tilted 26 deg about y (`fix gravity 1.0 chute
// 26.0`), Hooke with tangential history (`gran/hooke/history 2e5 NULL 50 NULL 0.5 0`: kn = 2e5,
// kt = 2/7 kn, mu = 0.5, no tangential dashpot), dt = 1e-4, skin 0.1, list checked every step.
//
// What differs, and why:
// * The state. LAMMPS reads data.chute, a flowing chute of its own, which is not shipped with
//   the Debian packages and so is not at hand here. This program builds a 40 x 20 base of
//   frozen grains (z jittered by +-0.1 d: a rough bed) and, above it, grains at rest on a
//   lattice of pitch 1.001 d upwards and 1.026 x 1.053 d across (whole rows in the cell),
//   jittered by less than half the gap (no overlaps; volume fraction 0.48), then runs `warmup`
//   steps untimed (default 40,000: t = 4 sqrt(d/g)): the bed falls into the pockets of the
//   base, compacts and slides down the 26 deg slope, so the timed steps see a dense flow.
//   It prints the listed pairs and contacts per grain of the timed state: compare these with
//   LAMMPS's 7.2 neighbours per atom within the force cutoff before comparing speeds.
// * Normal damping. LAMMPS's dashpot is gamma_n m* with gamma_n = 50; dosekit's is
//   2 beta sqrt(m* kn) with beta set so that the two agree for a pair of grains (m* = m/2). A
//   grain on the frozen base (m* = m in both) then has sqrt(2) times the LAMMPS value in
//   dosekit rather than 2 times: a small physical difference at the base, none in cost.
//
// usage: bench_dem_chute [steps=1000] [threads=1,2] [warmup=40000] [grains=32000] [STATE]
//                        [STATE.csv]
// The warm-up runs once (on the largest thread count); every thread count then times `steps`
// steps from that same state. threads = A/B (e.g. 1/2) instead runs `steps` (>= 100) steps
// once, alternating blocks of 50 steps between A and B threads, and prints each count's rate
// and their ratio: the results do not depend on the thread count, so this is one run, and
// the machine's drift in speed (minutes long on a shared guest) falls on both counts alike.
// With STATE (a file name): if the file exists the warmed state
// is read from it and the warm-up skipped, otherwise it is written there after the warm-up,
// so that repeated timings need not pay for the warm-up (~6 min for 32,000 grains on 2 cores).
// With STATE.csv the warmed state is also written as text (`x,y,z,vx,vy,vz,wx,wy,wz,d,frozen`,
// one grain a line) for a peer code: bench/peers/run_chute_side_by_side.sh feeds it to
// LIGGGHTS. Prints figures, asserts nothing (docs/performance.md).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "dosekit/dem/engine/contact/contact_batch.hpp"
#include "dosekit/dem/engine/system.hpp"

namespace {

namespace dem = dosekit::dem;

constexpr double kLx = 40.0, kLy = 20.0;  // periodic cell (grain diameters)
constexpr double kChuteDeg = 26.0;
constexpr double kKn = 2.0e5, kGammaN = 50.0, kMu = 0.5;
constexpr double kDt = 1.0e-4, kSkin = 0.1;

dem::System make_chute(std::size_t grains, int threads) {
  dem::System s;
  std::mt19937_64 rng(2026);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double r = 0.5, rho = 1.0;
  // Base: one grain per unit square, frozen, heights jittered (a rough bed).
  for (int iy = 0; iy < static_cast<int>(kLy); ++iy) {
    for (int ix = 0; ix < static_cast<int>(kLx); ++ix) {
      s.p.add(ix + 0.5, iy + 0.5, 0.1 * u(rng), r, rho);
      s.p.freeze(s.p.size() - 1);
    }
  }
  // Mobile grains: a lattice of pitch a, jittered by less than half the gap so that no two
  // grains overlap, at rest.
  const double a = 1.001;
  const int nx = static_cast<int>(kLx / a), ny = static_cast<int>(kLy / a);
  const double ax = kLx / nx, ay = kLy / ny;
  const double jitter = 0.45 * (std::min({a, ax, ay}) - 1.0);
  for (int iz = 0; s.p.size() < grains; ++iz) {
    for (int iy = 0; iy < ny && s.p.size() < grains; ++iy) {
      for (int ix = 0; ix < nx && s.p.size() < grains; ++ix) {
        s.p.add((ix + 0.5) * ax + jitter * u(rng), (iy + 0.5) * ay + jitter * u(rng),
                1.102 + iz * a + jitter * u(rng), r, rho);
      }
    }
  }
  const double top = 1.102 + (static_cast<double>(grains) / (nx * ny) + 1.0) * a;
  // gamma_n m* = 2 beta sqrt(m* kn) for a grain pair, m* = m / 2.
  const double m_pair = 0.5 * rho * std::numbers::pi / 6.0;
  const double beta = kGammaN * std::sqrt(m_pair) / (2.0 * std::sqrt(kKn));
  dem::ContactModel law;
  law.linear = dem::NormalLinear{kKn, kKn * 2.0 / 7.0, beta};
  law.linear.tangential_damping = false;
  law.tangential.mu = kMu;
  s.prm.pair = law;
  s.prm.wall = law;
  s.prm.dt_s = kDt;
  s.prm.skin_m = kSkin;
  s.prm.periodic.x = dem::PeriodicAxis{true, 0.0, kLx};
  s.prm.periodic.y = dem::PeriodicAxis{true, 0.0, kLy};
  // z: from below the base to above the fill; grains thrown higher share the top cells.
  s.prm.bounds = dem::Bounds{{0.0, 0.0, -1.0}, {kLx, kLy, top}};
  s.prm.threads = threads;
  const double th = kChuteDeg * std::numbers::pi / 180.0;
  s.gravity = dem::GravityProfile::constant({std::sin(th), 0.0, -std::cos(th)});
  s.setup();
  return s;
}

// The warmed state: the clock, then the grains and the list with its contact history (the
// state part of a run's checkpoint, dem::write_grains_state).
bool save_state(const dem::System& s, const std::string& path) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(&s.t_s), sizeof s.t_s);
  dem::write_grains_state(out, s);
  return static_cast<bool>(out.flush());
}
// Empty on success, else why the state could not be read (the reader names what is wrong).
std::string load_state(dem::System& s, const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in.read(reinterpret_cast<char*>(&s.t_s), sizeof s.t_s)) return "cannot read its clock";
  try {
    dem::read_grains_state(in, path, s);
  } catch (const std::exception& e) {
    return e.what();
  }
  return {};
}

bool write_csv(const dem::System& s, const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) return false;
  std::fprintf(f, "x,y,z,vx,vy,vz,wx,wy,wz,d,frozen\n");
  const dem::Particles& p = s.p;
  for (std::size_t i = 0; i < p.size(); ++i) {
    std::fprintf(f, "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%d\n", p.x[i],
                 p.y[i], p.z[i], p.vx[i], p.vy[i], p.vz[i], p.wx[i], p.wy[i], p.wz[i], 2.0 * p.r[i],
                 p.inv_m[i] == 0.0 ? 1 : 0);
  }
  return std::fclose(f) == 0;
}

struct Load {
  double pairs_per_grain, contacts_per_grain;
};

Load load_of(const dem::System& s) {
  std::size_t contacts = 0;
  for (auto t : s.nl.touching) contacts += t;
  const double n = static_cast<double>(s.p.size());
  // Full-list counts (each pair seen from both grains), as LAMMPS reports neighbours/atom.
  return {2.0 * static_cast<double>(s.nl.pairs()) / n, 2.0 * static_cast<double>(contacts) / n};
}

}  // namespace

int main(int argc, char** argv) {
  const long long steps = argc > 1 ? std::atoll(argv[1]) : 1000;
  std::vector<int> thread_counts;
  {
    std::stringstream list(argc > 2 ? argv[2] : "1,2");
    for (std::string item; std::getline(list, item, ',');)
      thread_counts.push_back(std::atoi(item.c_str()));
  }
  const std::string threads_arg = argc > 2 ? argv[2] : "1,2";
  const bool alternate = threads_arg.find('/') != std::string::npos;
  if (alternate) {
    thread_counts.clear();
    std::stringstream list(threads_arg);
    for (std::string item; std::getline(list, item, '/');)
      thread_counts.push_back(std::atoi(item.c_str()));
  }
  const long long warmup = argc > 3 ? std::atoll(argv[3]) : 40000;
  const long long grains = argc > 4 ? std::atoll(argv[4]) : 32000;
  const bool bad_threads =
      thread_counts.empty() || (alternate && (thread_counts.size() != 2 || steps < 100)) ||
      std::any_of(thread_counts.begin(), thread_counts.end(), [](int t) { return t < 1; });
  if (steps < 1 || warmup < 0 || grains < 1000 || bad_threads) {
    std::fprintf(stderr,
                 "usage: bench_dem_chute [steps>=1] [threads=1,2 or A/B, steps>=100] "
                 "[warmup>=0] [grains>=1000]\n");
    return 2;
  }
  const std::string state = argc > 5 ? argv[5] : "";
  const int most = *std::max_element(thread_counts.begin(), thread_counts.end());
  const bool have_state = !state.empty() && std::filesystem::exists(state);
  // Made for `grains` even when a state replaces them: the cell grid's top is set by the fill
  // (make_chute), and grains above it share the top layer of cells. (Made for 1,000, as this
  // once was, every grain above z = 3.5 d of a read 32,000-grain state was in that layer, 4 cells
  // high in all: 50-70 grains a cell, and the list build tested 9x the candidates.)
  dem::System warm = make_chute(static_cast<std::size_t>(grains), most);
  double warm_s = 0.0;
  if (have_state) {
    if (const std::string why = load_state(warm, state); !why.empty()) {
      std::fprintf(stderr, "bench_dem_chute: cannot read the state in '%s': %s\n", state.c_str(),
                   why.c_str());
      return 2;
    }
    std::printf("dosekit chute: warmed state read from %s\n", state.c_str());
  } else {
    const auto w0 = std::chrono::steady_clock::now();
    for (long long k = 0; k < warmup; ++k) warm.step();
    warm_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
    if (!state.empty() && !save_state(warm, state)) {
      std::fprintf(stderr, "bench_dem_chute: cannot write the state to '%s'\n", state.c_str());
      return 2;
    }
  }
  if (argc > 6 && !write_csv(warm, argv[6])) {
    std::fprintf(stderr, "bench_dem_chute: cannot write '%s'\n", argv[6]);
    return 2;
  }
  const Load before = load_of(warm);
  double vx = 0.0;  // mean velocity down the slope of the mobile grains: the bed flows
  std::size_t mobile = 0;
  for (std::size_t i = 0; i < warm.p.size(); ++i) {
    if (warm.p.inv_m[i] > 0.0) vx += warm.p.vx[i], ++mobile;
  }
  std::printf(
      "dosekit chute: %zu grains (%zu frozen base), state at t = %.2f sqrt(d/g) (warm-up "
      "%lld steps in %.4g s on %d threads, or read): %.2f listed neighbours and %.2f "
      "contacts per grain, mean velocity down the slope %.3f sqrt(g d)\n",
      warm.p.size(), warm.p.size() - mobile, warm.t_s, have_state ? 0LL : warmup, warm_s, most,
      before.pairs_per_grain, before.contacts_per_grain, vx / static_cast<double>(mobile));
  std::fflush(stdout);
  if (alternate) {
    dem::System s = warm;
    constexpr long long kBlock = 50;
    double wall[2] = {0.0, 0.0};
    long long done[2] = {0, 0};
    for (long long k = 0; k < steps; k += kBlock) {
      const int b = static_cast<int>((k / kBlock) % 2);
      s.prm.threads = thread_counts[static_cast<std::size_t>(b)];
      const long long m = std::min(kBlock, steps - k);
      const auto t0 = std::chrono::steady_clock::now();
      for (long long j = 0; j < m; ++j) s.step();
      wall[b] += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      done[b] += m;
    }
    const double n = static_cast<double>(s.p.size());
    const double rate_a = done[0] > 0 ? n * static_cast<double>(done[0]) / wall[0] : 0.0;
    const double rate_b = done[1] > 0 ? n * static_cast<double>(done[1]) / wall[1] : 0.0;
    std::printf(
        "dosekit chute: %zu grains, %lld steps alternating in blocks of %lld: %d threads "
        "%.4g particle-steps/s (%lld steps), %d threads %.4g (%lld steps), ratio %.3f\n",
        s.p.size(), steps, kBlock, thread_counts[0], rate_a, done[0], thread_counts[1], rate_b,
        done[1], rate_a > 0.0 ? rate_b / rate_a : 0.0);
    return 0;
  }
  double one = 0.0;
  for (int threads : thread_counts) {
    dem::System s = warm;  // the same state for every thread count
    s.prm.threads = threads;
    // Two list builds before the clock, as LAMMPS's `run` builds its lists in its setup: a
    // copied vector has no spare capacity, and the build alternates between two sets of list
    // buffers, so without them the first timed build would reallocate and fault in some 10 MB
    // of per-pair arrays inside the timing. A rebuild moves no grain.
    s.rebuild();
    s.rebuild();
    const std::uint64_t rebuilds0 = s.rebuilds, fused0 = s.steps_fused;
    const auto t0 = std::chrono::steady_clock::now();
    for (long long k = 0; k < steps; ++k) s.step();
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double rate = static_cast<double>(s.p.size()) * static_cast<double>(steps) / wall;
    if (threads == 1) one = rate;
    const Load after = load_of(s);
    std::printf(
        "dosekit chute: %zu grains, %lld steps, dt %g, threads %d: %.4g s wall, "
        "%.4g particle-steps/s (%.4g per thread), speed-up %s, %llu rebuilds, "
        "%llu steps integrated in the force pass, "
        "%.2f neighbours and %.2f contacts per grain at the end, contact kernel %s\n",
        s.p.size(), steps, kDt, threads, wall, rate, rate / threads,
        one > 0.0 ? std::to_string(rate / one).substr(0, 4).c_str() : "-",
        static_cast<unsigned long long>(s.rebuilds - rebuilds0),
        static_cast<unsigned long long>(s.steps_fused - fused0), after.pairs_per_grain,
        after.contacts_per_grain, dem::batch_kernel_name(dem::batch_kernel_for(s.prm.pair)));
    std::fflush(stdout);
  }
  return 0;
}
