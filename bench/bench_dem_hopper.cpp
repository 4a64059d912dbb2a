// Throughput of a hopper discharge in dosekit's DEM: particle-steps per second on 1 and 2
// threads, from a settled bed (`x_m,y_m,z_m,d_m`, e.g. written by `dosekit dem run --out`).
// usage: bench_dem_hopper BED.csv [steps=20000] [scenario=fig8]
// Prints figures, asserts nothing (docs/performance.md; bench/peers/run_side_by_side.sh runs
// it next to LIGGGHTS on the same bed).
#include <cstdio>
#include <cstdlib>
#include <string>

#include "dosekit/dem/run.hpp"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_dem_hopper BED.csv [steps] [scenario]\n");
    return 2;
  }
  const std::string bed = argv[1];
  const long long steps = argc > 2 ? std::atoll(argv[2]) : 20000;
  const std::string scenario = argc > 3 ? argv[3] : "fig8";
  double one = 0.0;
  for (int threads : {1, 2}) {
    dosekit::dem::CaseConfig c = dosekit::dem::default_case(scenario);
    c.init_bed_csv = bed;
    c.threads = threads;
    c.kill_after_steps = steps;  // stop after a fixed number of steps
    c.t_max_s = 100.0;
    const auto r = dosekit::dem::run_case(c);
    if (threads == 1) one = r.particle_steps_per_s;
    std::printf("dosekit %s: %zu grains, %llu steps, dt %.3g s, threads %d: %.4g s wall, "
                "%.4g particle-steps/s (%.4g per thread), speed-up %.2f, %llu rebuilds\n",
                scenario.c_str(), r.particles, static_cast<unsigned long long>(r.steps), r.dt_s,
                threads, r.wall_s, r.particle_steps_per_s, r.particle_steps_per_s / threads,
                one > 0.0 ? r.particle_steps_per_s / one : 1.0,
                static_cast<unsigned long long>(r.neighbor_rebuilds));
  }
  return 0;
}
