// Throughput of a hopper discharge in dosekit's DEM: particle-steps per second on 1 and 2
// threads, from a settled bed (`x_m,y_m,z_m,d_m`, e.g. written by `dosekit dem run --out`).
// usage: bench_dem_hopper BED.csv [steps=20000] [scenario=fig8] [threads=1,2] [key=value ...]
// The gate is shut for the first 200 steps (the run's first settle check; a given bed is
// taken as settled there) and then opens; the run stops after `steps` steps in all.
// key=value: CaseConfig fields set after those defaults (the TOML keys), e.g. width_m=0.06;
// `settle_ke_rel=1e-30 settle_t_max_s=100` keeps the gate shut for the whole run (a static bed).
// Prints figures, asserts nothing (docs/performance.md; bench/peers/run_side_by_side.sh runs
// it next to LIGGGHTS on the same bed).
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <sstream>
#include <string>
#include <vector>

#include "dosekit/dem/case/run.hpp"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(
        stderr,
        "usage: bench_dem_hopper BED.csv [steps] [scenario] [threads=1,2] [key=value ...]\n");
    return 2;
  }
  const std::string bed = argv[1];
  const long long steps = argc > 2 ? std::atoll(argv[2]) : 20000;
  const std::string scenario = argc > 3 ? argv[3] : "fig8";
  std::vector<int> thread_counts;
  {
    std::stringstream list(argc > 4 ? argv[4] : "1,2");
    for (std::string item; std::getline(list, item, ',');)
      thread_counts.push_back(std::atoi(item.c_str()));
  }
  if (steps < 1 || thread_counts.empty()) {
    std::fprintf(stderr, "bench_dem_hopper: steps must be >= 1 and threads a list like 1,2\n");
    return 2;
  }
  double one = 0.0;
  for (int threads : thread_counts) {
    if (threads < 1) {
      std::fprintf(stderr, "bench_dem_hopper: thread counts must be >= 1\n");
      return 2;
    }
    dosekit::dem::CaseConfig c = dosekit::dem::default_case(scenario);
    c.init_bed_csv = bed;
    c.threads = threads;
    c.settle_t_max_s = 0.0;      // the bed is settled: open the gate at the first check
    c.kill_after_steps = steps;  // stop after a fixed number of steps
    c.t_max_s = 100.0;
    c.jam_window_s = 100.0;
    for (int a = 5; a < argc; ++a) {
      const std::string kv = argv[a];
      const auto eq = kv.find('=');
      if (eq == std::string::npos) {
        std::fprintf(stderr, "bench_dem_hopper: expected key=value, got '%s'\n", kv.c_str());
        return 2;
      }
      try {
        dosekit::dem::set_field(c, kv.substr(0, eq), kv.substr(eq + 1));
      } catch (const std::exception& e) {
        std::fprintf(stderr, "bench_dem_hopper: %s: %s\n", kv.c_str(), e.what());
        return 2;
      }
    }
    dosekit::dem::CaseResult r;
    try {
      r = dosekit::dem::run_case(c);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "bench_dem_hopper: %s\n", e.what());
      return 2;
    }
    if (threads == 1) one = r.particle_steps_per_s;
    // r.particles: grains in the bed; particle-steps count the grains still in the hopper.
    std::printf(
        "dosekit %s: %zu grains, %llu steps, dt %.9g s, threads %d: %.4g s wall, "
        "%.4g particle-steps/s (%.4g per thread), speed-up %s, %llu rebuilds, "
        "%.4g kg discharged, contact kernel %s\n",
        scenario.c_str(), r.particles, static_cast<unsigned long long>(r.steps), r.dt_s, threads,
        r.wall_s, r.particle_steps_per_s, r.particle_steps_per_s / threads,
        one > 0.0 ? std::to_string(r.particle_steps_per_s / one).substr(0, 4).c_str() : "-",
        static_cast<unsigned long long>(r.neighbor_rebuilds), r.mass_discharged_kg,
        r.contact_kernel.c_str());
    std::fflush(stdout);
  }
  return 0;
}
