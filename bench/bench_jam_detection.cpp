// Monte Carlo characterisation of the dose estimator's jam test and of its filter's calibration
// (docs/estimator.md, "Jam detection: Monte Carlo"). Prints tables, asserts nothing.
//
// usage: bench_jam_detection [runs_per_cell=250] [false_alarm_hours_per_cell=2.5] [seed=1]
//                            [correction_sigma0=0.15/sqrt(3)]
// (the false-alarm part runs 8 cells per design target)
//
// Per run: the HIL bench's sensors (hil::Sensors with its defaults: 50 Hz, load cell 0.2 g
// 1 sigma, 0.1 g LSB, x3 with the vibrator, accelerometer 0.02 m/s^2 + 0.01 bias + 0.005 LSB)
// plus the bench's sensor faults (5 % dropouts, 1 % spikes of 10 g / 5 m/s^2); a constant true
// flow F, a prior wrong by a factor drawn in [0.85, 1.15]; the gate opens at 0.5 s, the flow
// stops at a time drawn in [3, 5] s and the run ends 2 s later. The estimator is configured as
// dosekit-flight configures it (mass sigma 0.2 g, accelerometer sigma 0.02 m/s^2, the bench's
// process noise: flow_noise_rel 0.001, correction_noise 3e-4; jam_flow_tolerance 0.35,
// spike_reseat_ticks 3, jam_window_s 1 s, stale after 5 ticks), and told the prior's error spread:
// correction_sigma0 = the sigma of the uniform [0.85, 1.15] draw, 0.15/sqrt(3) (the fourth argument
// overrides it; dosekit-flight uses 0.3). Figures per cell of flow x g x vibrator:
//   P(<=1 s): detection within 1 s of the stop; lat50/lat99: latency quantiles (s; inf = not
//   detected within 2 s); cover1: fraction of runs whose 1-sigma band of the predicted
//   completion time, 1 s before the stop, holds the true completion time; NEES95: fraction of
//   ticks (from 1 s after opening to the stop) whose NEES of [m, r] lies in the two-sided 95 %
//   chi^2(2) band [0.0506, 7.378]; NEESlo: fraction below it (covariance too large);
//   FA: false jam alarms before the stop; t99min: the bound below for this cell's lambda and
//   sigma (inf: > 2 s).
// Detection bound. Even knowing the stop time tau, the mass and the flow lambda before it, a
// test must tell "mass_i = m + lambda (t_i - tau)" from "mass_i = m" in white noise sigma at
// rate f; by Neyman-Pearson, the event "alarm within t after tau" has power 1 - beta only if
// D(t) = (lambda / sigma) sqrt(sum_{i=1..f t} (i / f)^2) >= z(alpha) + z(beta), where alpha,
// its probability without a stop, is at least the false-alarm rate times t (a stationary test:
// rate 1e-4 per hour, t = 1 s: alpha = 2.8e-8, z = 5.43; beta = 0.01, z = 2.33). t99min is
// the least t with D(t) >= 7.76; D(1 s) >= 7.76 needs lambda >= 7.76 sqrt(3 / f) sigma per s
// (to first order in 1/f t).
// Then long no-jam runs (flowing for hours) count false alarms at the design target (1e-4 per
// hour) and at relaxed targets, to check the ARL equation where alarms are frequent enough to
// count.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <random>
#include <vector>

#include "dosekit/flight/dose_estimator.hpp"
#include "dosekit/flight/flow_change_test.hpp"
#include "dosekit/flight/flow_prior.hpp"
#include "dosekit/flight/units.hpp"
#include "dosekit/hil/sensors.hpp"

namespace {

namespace fl = dosekit::flight;
namespace hil = dosekit::hil;
constexpr double kG0 = fl::kG0;

struct RunSetup {
  double flow_kg_s, g_m_s2;
  bool vib;
  double c_true;  // true flow / prior flow
  double t_jam_s, t_end_s;
  double target_kg;
  double fa_per_h = 1e-4;
  std::uint64_t seed;
};

struct RunOut {
  double latency_s = std::numeric_limits<double>::infinity();
  int false_alarms = 0;
  double flowing_s = 0;
  bool have_cover = false, covered = false;
  long nees_ticks = 0, nees_in = 0, nees_low = 0;
};

double correction_sigma0 = 0.15 / std::sqrt(3.0);

// Upper-tail standard normal quantile z(p) (p in (0, 0.5)) by bisection on erfc.
double z_upper(double p) {
  double lo = 0.0, hi = 40.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (0.5 * std::erfc(mid / std::sqrt(2.0)) > p) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return 0.5 * (lo + hi);
}

// Least time after a stop at which the bound above allows detection with probability 0.99 at
// a false-alarm rate of fa_per_h; inf beyond t_max_s.
double t99_bound_s(double lambda_kg_s, double sigma_kg, double rate_hz, double fa_per_h,
                   double t_max_s) {
  const double need = z_upper(0.01);
  double sum = 0.0;
  for (long i = 1; static_cast<double>(i) <= t_max_s * rate_hz + 1e-9; ++i) {
    const double t = static_cast<double>(i) / rate_hz;
    sum += t * t;
    const double d = lambda_kg_s / sigma_kg * std::sqrt(sum);
    if (d >= z_upper(fa_per_h / 3600.0 * t) + need) return t;
  }
  return std::numeric_limits<double>::infinity();
}

hil::SensorConfig bench_sensors() {
  hil::SensorConfig s;  // the HIL defaults
  s.dropout_p = 0.05;
  s.spike_p = 0.01;
  return s;
}

RunOut run_one(const RunSetup& rs) {
  RunOut out;
  const hil::SensorConfig sc = bench_sensors();
  hil::Sensors sensors(sc, rs.seed);
  const double dt = 1.0 / sc.rate_hz;
  fl::DoseConfig<double> cfg;
  // Prior at g: F / c_true (sqrt law through g).
  const double p_at_g = rs.flow_kg_s / rs.c_true;
  cfg.prior = fl::FlowPrior<double>::sqrt_law(p_at_g / std::sqrt(rs.g_m_s2 / kG0), kG0).value();
  cfg.target_mass_kg = rs.target_kg;
  cfg.mass_sigma_kg = 2e-4;
  cfg.accel_sigma_m_s2 = 0.02;
  cfg.flow_noise_rel = 0.001;
  cfg.correction_noise = 3e-4;
  cfg.correction_sigma0 = correction_sigma0;
  cfg.tick_s = dt;
  cfg.jam_flow_tolerance = 0.35;
  cfg.spike_reseat_ticks = 3;
  cfg.jam_window_s = 1.0;
  cfg.stale_after_s = 5 * dt;
  cfg.jam_false_alarms_per_h = rs.fa_per_h;
  fl::DoseEstimator<double> est;
  if (est.configure(cfg) != fl::Status::ok) {
    std::fprintf(stderr, "configure failed\n");
    std::exit(1);
  }
  const double t_open = 0.5;
  const double t_done_true = t_open + rs.target_kg / rs.flow_kg_s;
  const double t_cover = rs.t_jam_s - 1.0;
  double mass = 0.0;
  const long n = static_cast<long>(std::floor(rs.t_end_s / dt));
  for (long i = 0; i <= n; ++i) {
    const double t = static_cast<double>(i) * dt;
    const bool gate = t >= t_open - 1e-9;
    const bool flowing_prev = t - dt >= t_open - 1e-9 && t - dt < rs.t_jam_s - 1e-9;
    if (i > 0 && flowing_prev) mass += rs.flow_kg_s * dt;
    const bool flowing_now = gate && t < rs.t_jam_s - 1e-9;
    const hil::SensorSample s = sensors.sample(rs.g_m_s2, mass, rs.vib && gate);
    fl::DoseSample<double> d;
    d.t_s = t;
    d.accel_m_s2 = s.accel_m_s2;
    d.accel_valid = s.accel_valid;
    d.mass_kg = s.load_kg;
    d.mass_valid = s.load_valid;
    d.gate_open = gate;
    d.vibrator_on = rs.vib && gate;
    (void)est.update(d);
    const auto& e = est.estimate();
    if (e.jam_detected_now) {
      if (t < rs.t_jam_s) {
        ++out.false_alarms;
      } else if (!std::isfinite(out.latency_s)) {
        out.latency_s = t - rs.t_jam_s;
      }
    }
    if (flowing_now) out.flowing_s += dt;
    if (flowing_now && t >= t_open + 1.0) {
      // NEES of [m, r] against the truth (the flow over the coming interval is F).
      const double em = e.mass_kg - mass, er = e.flow_kg_s - rs.flow_kg_s;
      const double a = e.mass_sd_kg * e.mass_sd_kg, b = e.mass_flow_cov,
                   c = e.flow_sd_kg_s * e.flow_sd_kg_s;
      const double det = a * c - b * b;
      if (det > 0) {
        const double nees = (c * em * em - 2 * b * em * er + a * er * er) / det;
        ++out.nees_ticks;
        if (nees >= 0.0506 && nees <= 7.378) ++out.nees_in;
        if (nees < 0.0506) ++out.nees_low;
      }
    }
    if (!out.have_cover && t >= t_cover && e.t_done_valid && e.t_done_sd_s > 0) {
      out.have_cover = true;
      out.covered = std::fabs(e.t_done_s - t_done_true) <= e.t_done_sd_s;
    }
  }
  return out;
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const auto k = static_cast<std::size_t>(std::min<double>(
      static_cast<double>(v.size() - 1), std::floor(q * static_cast<double>(v.size()))));
  return v[k];
}

}  // namespace

int main(int argc, char** argv) {
  const int runs = argc > 1 ? std::atoi(argv[1]) : 250;
  const double fa_hours = argc > 2 ? std::atof(argv[2]) : 2.5;
  const std::uint64_t seed0 = argc > 3 ? std::strtoull(argv[3], nullptr, 10) : 1;
  if (argc > 4) correction_sigma0 = std::atof(argv[4]);
  if (!(runs > 0) || !(fa_hours >= 0.0) || !(correction_sigma0 > 0.0)) {
    std::fprintf(stderr, "usage: bench_jam_detection [runs>0] [hours>=0] [seed] [sigma0>0]\n");
    return 2;
  }
  const std::array<double, 7> flows_g_s{0.1, 0.5, 1.0, 2.0, 5.0, 10.0, 50.0};
  const hil::SensorConfig sc_bound = bench_sensors();
  const std::array<double, 4> gs_g0{0.16, 0.38, 1.0, 2.0};
  std::mt19937_64 rng(seed0);
  std::uniform_real_distribution<double> u_c(0.85, 1.15), u_jam(3.0, 5.0);

  std::printf("# jam detection and filter calibration, %d runs per cell, correction_sigma0 %.4f\n",
              runs, correction_sigma0);
  std::printf("%8s %5s %4s %6s %8s %7s %7s %7s %7s %7s %7s %4s\n", "flow_g/s", "g/g0", "vib",
              "runs", "P(<=1s)", "lat50", "lat99", "t99min", "cover1", "NEES95", "NEESlo", "FA");
  long all_runs = 0, all_det = 0, all_cov_n = 0, all_cov = 0, all_nees_n = 0, all_nees = 0,
       all_fa = 0;
  double all_flow_s = 0;
  std::uint64_t seed = seed0 * 1000003u;
  for (double f : flows_g_s) {
    for (double gg : gs_g0) {
      for (int vib = 0; vib < 2; ++vib) {
        std::vector<double> lat;
        long det = 0, cov_n = 0, cov = 0, nees_n = 0, nees = 0, nees_lo = 0, fa = 0;
        for (int r = 0; r < runs; ++r) {
          RunSetup rs;
          rs.flow_kg_s = f * 1e-3;
          rs.g_m_s2 = gg * kG0;
          rs.vib = vib != 0;
          rs.c_true = u_c(rng);
          rs.t_jam_s = u_jam(rng);
          rs.t_end_s = rs.t_jam_s + 2.0;
          rs.target_kg = rs.flow_kg_s * (rs.t_jam_s + 3.0);  // completes after the stop
          rs.seed = ++seed;
          const RunOut o = run_one(rs);
          lat.push_back(o.latency_s);
          if (o.latency_s <= 1.0) ++det;
          if (o.have_cover) {
            ++cov_n;
            if (o.covered) ++cov;
          }
          nees_n += o.nees_ticks;
          nees += o.nees_in;
          nees_lo += o.nees_low;
          fa += o.false_alarms;
          all_flow_s += o.flowing_s;
        }
        const double nn = nees_n ? static_cast<double>(nees_n) : 1.0;
        // The load cell's sigma at the sensor: white noise and the LSB's uniform error.
        const double sig_w = sc_bound.load_noise_kg * (vib ? sc_bound.load_noise_vib_factor : 1.0);
        const double sig =
            std::sqrt(sig_w * sig_w + sc_bound.load_quant_kg * sc_bound.load_quant_kg / 12.0);
        const double t99 = t99_bound_s(f * 1e-3, sig, sc_bound.rate_hz, 1e-4, 2.0);
        std::printf("%8.1f %5.2f %4s %6d %8.4f %7.3f %7.3f %7.3f %7.3f %7.3f %7.3f %4ld\n", f, gg,
                    vib ? "on" : "off", runs, static_cast<double>(det) / runs, quantile(lat, 0.5),
                    quantile(lat, 0.99), t99,
                    cov_n ? static_cast<double>(cov) / static_cast<double>(cov_n) : 0.0,
                    static_cast<double>(nees) / nn, static_cast<double>(nees_lo) / nn, fa);
        all_runs += runs;
        all_det += det;
        all_cov_n += cov_n;
        all_cov += cov;
        all_nees_n += nees_n;
        all_nees += nees;
        all_fa += fa;
      }
    }
  }
  std::printf(
      "all: %ld runs, P(<=1s) %.4f, cover1 %.4f (%ld runs with a prediction), NEES95 %.4f"
      ", false alarms %ld in %.2f h of flow before the stops\n",
      all_runs, static_cast<double>(all_det) / static_cast<double>(all_runs),
      static_cast<double>(all_cov) / static_cast<double>(all_cov_n), all_cov_n,
      static_cast<double>(all_nees) / static_cast<double>(all_nees_n), all_fa, all_flow_s / 3600.0);

  // False alarms over long flows, no jam: at the design target and at relaxed ones.
  if (fa_hours > 0.0) {
    std::printf("\n# false jam alarms in long flows (no jam), %.2f h per cell, vibrator on/off\n",
                fa_hours);
    std::printf("%12s %10s %8s %12s\n", "design_per_h", "hours", "alarms", "measured_per_h");
    for (double target : {1e-4, 30.0, 3600.0}) {
      long alarms = 0;
      double hours = 0;
      for (double f : {0.5, 50.0}) {
        for (double gg : {0.16, 2.0}) {
          for (int vib = 0; vib < 2; ++vib) {
            RunSetup rs;
            rs.flow_kg_s = f * 1e-3;
            rs.g_m_s2 = gg * kG0;
            rs.vib = vib != 0;
            rs.c_true = u_c(rng);
            rs.t_jam_s = 0.5 + fa_hours * 3600.0;
            rs.t_end_s = rs.t_jam_s;
            rs.target_kg = 1e9;
            rs.fa_per_h = target;
            rs.seed = ++seed;
            const RunOut o = run_one(rs);
            // Time armed: flowing minus the settle time after opening (1 s).
            hours += (o.flowing_s - 1.0) / 3600.0;
            alarms += o.false_alarms;
          }
        }
      }
      std::printf("%12.4g %10.2f %8ld %12.4g\n", target, hours, alarms,
                  static_cast<double>(alarms) / hours);
    }
  }

  // The ARL equation itself. Plain CUSUM on iid N(0, 1) increments (Siegmund's assumption),
  // and FlowChangeTest on masses that follow its own filter model (drift d per tick, random
  // walk q = (rho d)^2 + 1e-6, unit white noise: its innovations are N(0, 1)), whose clipping
  // at k + h/3 only removes increments: its run length is at least the plain one. Mean ticks
  // between false alarms, up to 200 alarms or 2e6 ticks per row.
  std::printf("\n# CUSUM run length (k = 2.5): design vs plain CUSUM vs FlowChangeTest\n");
  std::printf("%12s %8s %14s %16s\n", "design_ticks", "h", "plain_ticks", "test_ticks");
  std::normal_distribution<double> n01(0.0, 1.0);
  for (double arl : {1e2, 1e3, 1e4}) {
    const double h = fl::cusum_threshold(2.5, arl);
    const long cap = 2000000;
    long ticks = 0, alarms = 0;
    double g = 0.0;
    while (alarms < 200 && ticks < cap) {
      ++ticks;
      g = std::max(0.0, g - n01(rng) - 2.5);
      if (g > h) {
        ++alarms;
        g = 0.0;
      }
    }
    const double plain = alarms ? static_cast<double>(ticks) / static_cast<double>(alarms) : 0.0;
    fl::FlowChangeTest<double> test;
    if (test.configure({1.0, 0.2, 0.5, 0.5, h}) != fl::Status::ok) return 1;
    const double d = 0.5, q = 0.2 * 0.2 * d * d + 1e-6;
    double m = 0.0;
    long t_ticks = 0, t_alarms = 0;
    while (t_alarms < 200 && t_ticks < cap) {
      m += d + std::sqrt(q) * n01(rng);
      ++t_ticks;
      if (test.observe(1.0, m + n01(rng), 1.0, d, true) == fl::FlowEvent::jam) {
        ++t_alarms;
        test.reset();  // back to "flowing", re-seated on the next sample
      }
    }
    char test_col[32];
    if (t_alarms > 0) {
      std::snprintf(test_col, sizeof test_col, "%.1f (%ld)",
                    static_cast<double>(t_ticks) / static_cast<double>(t_alarms), t_alarms);
    } else {
      std::snprintf(test_col, sizeof test_col, "> %ld (0)", cap);
    }
    std::printf("%12.0f %8.4f %14.1f %16s\n", arl, h, plain, test_col);
  }
  return 0;
}
