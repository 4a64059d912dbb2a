#include "dosekit/dem/engine/particles.hpp"

#include <numbers>

#include <omp.h>

namespace dosekit::dem {

void Particles::add(double px, double py, double pz, double radius, double density) {
  x.push_back(px);
  y.push_back(py);
  z.push_back(pz);
  for (auto* v : {&vx, &vy, &vz, &wx, &wy, &wz, &fx, &fy, &fz, &tx, &ty, &tz}) v->push_back(0.0);
  r.push_back(radius);
  const double mass = density * (4.0 / 3.0) * std::numbers::pi * radius * radius * radius;
  m.push_back(mass);
  inv_m.push_back(1.0 / mass);
  inv_i.push_back(1.0 / (0.4 * mass * radius * radius));
  id.push_back(next_id++);
  active.push_back(1);
  for (std::size_t k = 0; k < kWallSlots; ++k) walls.push_back(WallSlot{});
}

void Particles::freeze(std::size_t i) {
  vx[i] = vy[i] = vz[i] = wx[i] = wy[i] = wz[i] = 0.0;
  inv_m[i] = 0.0;
  inv_i[i] = 0.0;
}

namespace {
// v[k] <- v[order[k]] through `scratch`, which leaves holding v's old buffer: one scratch
// buffer serves every array of a grain field in turn, so a re-sort allocates (and the kernel
// zero-fills) nothing once the buffers have their size.
template <class T>
void permute(std::vector<T>& v, const std::vector<std::uint32_t>& order, std::size_t per_grain,
             std::vector<T>& scratch, int threads) {
  scratch.resize(order.size() * per_grain);
  const long long n = static_cast<long long>(order.size());
#pragma omp parallel for num_threads(threads) schedule(static)
  for (long long kk = 0; kk < n; ++kk) {
    const auto k = static_cast<std::size_t>(kk);
    for (std::size_t s = 0; s < per_grain; ++s)
      scratch[k * per_grain + s] = v[order[k] * per_grain + s];
  }
  v.swap(scratch);
}
}  // namespace

void Particles::reorder(const std::vector<std::uint32_t>& order, int threads) {
  for (auto* v : {&x, &y, &z, &vx, &vy, &vz, &wx, &wy, &wz, &fx, &fy, &fz, &tx, &ty, &tz, &r, &m,
                  &inv_m, &inv_i}) {
    permute(*v, order, 1, scratch_, threads);
  }
  permute(id, order, 1, scratch_id_, threads);
  permute(active, order, 1, scratch_active_, threads);
  permute(walls, order, kWallSlots, scratch_walls_, threads);
}

}  // namespace dosekit::dem
