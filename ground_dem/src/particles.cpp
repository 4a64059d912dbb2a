#include "dosekit/dem/particles.hpp"

#include <numbers>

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
template <class T>
void permute(std::vector<T>& v, const std::vector<std::uint32_t>& order) {
  std::vector<T> out(order.size());
  for (std::size_t k = 0; k < order.size(); ++k) out[k] = v[order[k]];
  v.swap(out);
}
}  // namespace

void Particles::reorder(const std::vector<std::uint32_t>& order) {
  for (auto* v : {&x, &y, &z, &vx, &vy, &vz, &wx, &wy, &wz, &fx, &fy, &fz, &tx, &ty, &tz, &r, &m,
                  &inv_m, &inv_i}) {
    permute(*v, order);
  }
  permute(id, order);
  permute(active, order);
  std::vector<WallSlot> out(order.size() * kWallSlots);
  for (std::size_t k = 0; k < order.size(); ++k) {
    for (std::size_t s = 0; s < kWallSlots; ++s) out[k * kWallSlots + s] = walls[order[k] * kWallSlots + s];
  }
  walls.swap(out);
}

}  // namespace dosekit::dem
