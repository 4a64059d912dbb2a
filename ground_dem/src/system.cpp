#include "dosekit/dem/system.hpp"

#include <algorithm>
#include <cmath>

namespace dosekit::dem {
namespace {

// Velocities a half kick h ahead, where the velocity-dependent forces (dashpots) are evaluated.
inline void predict_velocity(Particles& q, std::size_t i, double h) {
  q.pvx[i] = q.vx[i] + h * q.fx[i] * q.inv_m[i];
  q.pvy[i] = q.vy[i] + h * q.fy[i] * q.inv_m[i];
  q.pvz[i] = q.vz[i] + h * q.fz[i] * q.inv_m[i];
  q.pwx[i] = q.wx[i] + h * q.tx[i] * q.inv_i[i];
  q.pwy[i] = q.wy[i] + h * q.ty[i] * q.inv_i[i];
  q.pwz[i] = q.wz[i] + h * q.tz[i] * q.inv_i[i];
}

}  // namespace

void System::setup() {
  rebuild();
  predict_velocities(0.0);
  compute_forces(0.0);
}

void System::predict_velocities(double h) {
  Particles& q = p;
  const std::size_t n = q.size();
  for (auto* v : {&q.pvx, &q.pvy, &q.pvz, &q.pwx, &q.pwy, &q.pwz}) v->resize(n);
  const long long nn = static_cast<long long>(n);
#pragma omp parallel for num_threads(prm.threads) schedule(static)
  for (long long ii = 0; ii < nn; ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    predict_velocity(q, i, h);
  }
}

void System::rebuild() {
  nl.build(p, walls, prm.skin_m, prm.periodic, prm.bounds, prm.threads);
  ++rebuilds;
}

void System::step() {
  const double dt = prm.dt_s;
  const double h = 0.5 * dt;
  const long long n = static_cast<long long>(p.size());
  Particles& q = p;
  for (auto* v : {&q.pvx, &q.pvy, &q.pvz, &q.pwx, &q.pwy, &q.pwz}) v->resize(p.size());
  // One pass: first half kick, drift, displacement since the last build (over every grain, as
  // the rebuild test always was) and the velocities predicted to the force time.
  double disp2 = 0.0;
  const NeighborList& list = nl;
#pragma omp parallel for num_threads(prm.threads) schedule(static) reduction(max : disp2)
  for (long long ii = 0; ii < n; ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    if (q.active[i]) {
      q.vx[i] += h * q.fx[i] * q.inv_m[i];
      q.vy[i] += h * q.fy[i] * q.inv_m[i];
      q.vz[i] += h * q.fz[i] * q.inv_m[i];
      q.x[i] += dt * q.vx[i];
      q.y[i] += dt * q.vy[i];
      q.z[i] += dt * q.vz[i];
      q.wx[i] += h * q.tx[i] * q.inv_i[i];
      q.wy[i] += h * q.ty[i] * q.inv_i[i];
      q.wz[i] += h * q.tz[i] * q.inv_i[i];
    }
    const double dx = q.x[i] - list.x0[i], dy = q.y[i] - list.y0[i], dz = q.z[i] - list.z0[i];
    disp2 = std::max(disp2, dx * dx + dy * dy + dz * dz);
    predict_velocity(q, i, h);
  }
  const double half_skin = 0.5 * prm.skin_m;
  if (disp2 > half_skin * half_skin) {
    rebuild();
    predict_velocities(h);  // the rebuild re-sorted the grains (the scratch is not carried)
  }
  t_s += dt;
  compute_forces(h);  // the second half kick is done per grain in the force pass
  ++steps;
}

void System::compute_forces(double kick_h) {
  const double dt = prm.dt_s;
  const long long n = static_cast<long long>(p.size());
  const Vec3 g = gravity.at(t_s - gravity_t0_s);
  const bool wrap_x = prm.periodic.x.on, wrap_y = prm.periodic.y.on;
  const double Lx = prm.periodic.x.length(), Ly = prm.periodic.y.length();
  Particles& q = p;
  NeighborList& list = nl;
  const ContactModel& law = prm.pair;
  const ContactModel& wlaw = prm.wall;
  const bool need_r_eff = law.hertz || law.rolling.mu_r > 0.0;
  double worst = worst_overlap_rel;

  // Pass 1: each pair once (i's own pairs are contiguous); force on i summed here, the
  // reaction and j's torque parked in the pair's slot.
#pragma omp parallel for num_threads(prm.threads) schedule(static) reduction(max : worst)
  for (long long ii = 0; ii < n; ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    Vec3 f_i, t_i;
    const bool act_i = q.active[i] != 0;
    const Vec3 x_i{q.x[i], q.y[i], q.z[i]};
    const Vec3 v_i{q.pvx[i], q.pvy[i], q.pvz[i]};
    const Vec3 w_i{q.pwx[i], q.pwy[i], q.pwz[i]};
    const double r_i = q.r[i];
    for (std::uint32_t k = list.start[i]; k < list.start[i + 1]; ++k) {
      const std::uint32_t j = list.partner[k];
      Vec3 d{x_i.x - q.x[j], x_i.y - q.y[j], x_i.z - q.z[j]};
      if (wrap_x) d.x = min_image(d.x, Lx);
      if (wrap_y) d.y = min_image(d.y, Ly);
      const double r_sum = r_i + q.r[j];
      const double d2 = dot(d, d);
      if (d2 >= r_sum * r_sum || !act_i || !q.active[j]) {
        if (list.touching[k]) {  // contact just ended: forget its history
          list.hist[k] = ContactHistory{};
          list.touching[k] = 0;
        }
        continue;
      }
      list.touching[k] = 1;
      const double dist = std::sqrt(d2);
      const Vec3 nrm = (1.0 / dist) * d;
      const double overlap = r_sum - dist;
      const double r_j = q.r[j];
      worst = std::max(worst, overlap / (2.0 * std::min(r_i, r_j)));
      const double m_eff = list.m_eff[k];  // set at the build (frozen grains: infinite mass)
      const double r_eff = need_r_eff ? r_i * r_j / r_sum : 0.0;  // linear, no rolling: unused
      const Vec3 v_rel{v_i.x - q.pvx[j], v_i.y - q.pvy[j], v_i.z - q.pvz[j]};
      const Vec3 w_j{q.pwx[j], q.pwy[j], q.pwz[j]};
      const ContactOut o =
          law.eval(nrm, overlap, r_i, r_j, m_eff, r_eff, v_rel, w_i, w_j, dt, list.hist[k]);
      f_i = f_i + o.f;
      t_i = t_i + o.t_i;
      const std::uint32_t slot = list.rpos[k];  // j's gather reads these in sequence
      list.pair_f[slot] = o.f;
      list.pair_tj[slot] = o.t_j;
    }
    q.fx[i] = f_i.x;
    q.fy[i] = f_i.y;
    q.fz[i] = f_i.z;
    q.tx[i] = t_i.x;
    q.ty[i] = t_i.y;
    q.tz[i] = t_i.z;
  }

  // Pass 2: per grain in fixed order: reactions from pairs where it is j, walls, gravity.
  const std::vector<Wall>& wall_list = walls;
#pragma omp parallel for num_threads(prm.threads) schedule(static) reduction(max : worst)
  for (long long ii = 0; ii < n; ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    if (!q.active[i]) continue;
    Vec3 f{q.fx[i], q.fy[i], q.fz[i]};
    Vec3 t{q.tx[i], q.ty[i], q.tz[i]};
    for (std::uint32_t k = list.rstart[i]; k < list.rstart[i + 1]; ++k) {
      const std::uint32_t pk = list.rpair[k];
      if (!list.touching[pk]) continue;
      f = f - list.pair_f[k];
      t = t + list.pair_tj[k];
    }
    const Vec3 x_i{q.x[i], q.y[i], q.z[i]};
    const double r_i = q.r[i];
    WallSlot* slots = &q.walls[i * kWallSlots];
    for (std::uint32_t k = list.wstart[i]; k < list.wstart[i + 1]; ++k) {
      const int w = list.wlist[k];
      Vec3 c;
      bool touching = wall_list[static_cast<std::size_t>(w)].closest_point(x_i, c);
      Vec3 d = x_i - c;
      const double d2 = dot(d, d);
      touching = touching && d2 < r_i * r_i && d2 > 0.0;
      WallSlot* slot = nullptr;
      for (std::size_t s = 0; s < kWallSlots; ++s) {
        if (slots[s].wall == w) slot = &slots[s];
      }
      if (!touching) {
        if (slot != nullptr) *slot = WallSlot{};
        continue;
      }
      if (slot == nullptr) {
        for (std::size_t s = 0; s < kWallSlots && slot == nullptr; ++s) {
          if (slots[s].wall < 0) slot = &slots[s];
        }
        if (slot == nullptr) continue;  // more than kWallSlots walls at once: ignore extra
        slot->wall = w;
      }
      const double dist = std::sqrt(d2);
      const Vec3 nrm = (1.0 / dist) * d;
      const double overlap = r_i - dist;
      worst = std::max(worst, overlap / (2.0 * r_i));
      ContactHistory h{{slot->xi[0], slot->xi[1], slot->xi[2]},
                       {slot->m_roll[0], slot->m_roll[1], slot->m_roll[2]}};
      const Vec3 v_i{q.pvx[i], q.pvy[i], q.pvz[i]};
      const Vec3 w_i{q.pwx[i], q.pwy[i], q.pwz[i]};
      const ContactOut o = wlaw.eval(nrm, overlap, r_i, 0.0, q.m[i], r_i, v_i, w_i, Vec3{}, dt, h);
      slot->xi[0] = h.xi.x;
      slot->xi[1] = h.xi.y;
      slot->xi[2] = h.xi.z;
      slot->m_roll[0] = h.m_roll.x;
      slot->m_roll[1] = h.m_roll.y;
      slot->m_roll[2] = h.m_roll.z;
      f = f + o.f;
      t = t + o.t_i;
    }
    f = f + q.m[i] * g;
    q.fx[i] = f.x;
    q.fy[i] = f.y;
    q.fz[i] = f.z;
    q.tx[i] = t.x;
    q.ty[i] = t.y;
    q.tz[i] = t.z;
    if (kick_h != 0.0) {  // second half kick of velocity Verlet, this grain's forces are final
      q.vx[i] += kick_h * q.fx[i] * q.inv_m[i];
      q.vy[i] += kick_h * q.fy[i] * q.inv_m[i];
      q.vz[i] += kick_h * q.fz[i] * q.inv_m[i];
      q.wx[i] += kick_h * q.tx[i] * q.inv_i[i];
      q.wy[i] += kick_h * q.ty[i] * q.inv_i[i];
      q.wz[i] += kick_h * q.tz[i] * q.inv_i[i];
    }
  }
  worst_overlap_rel = worst;
}

double System::kinetic_energy() const {
  double e = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!p.active[i]) continue;
    e += 0.5 * p.m[i] * (p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i] + p.vz[i] * p.vz[i]);
    if (p.inv_i[i] > 0.0) {
      e += 0.5 / p.inv_i[i] * (p.wx[i] * p.wx[i] + p.wy[i] * p.wy[i] + p.wz[i] * p.wz[i]);
    }
  }
  return e;
}

}  // namespace dosekit::dem
