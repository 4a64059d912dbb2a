#include "dosekit/dem/engine/walls.hpp"

#include <algorithm>
#include <stdexcept>

namespace dosekit::dem {

Vec3 closest_on_segment(Vec3 p, Vec3 a, Vec3 b) {
  const Vec3 ab = b - a;
  const double l2 = dot(ab, ab);
  double s = l2 > 0.0 ? dot(p - a, ab) / l2 : 0.0;
  s = std::clamp(s, 0.0, 1.0);
  return a + s * ab;
}

Wall Wall::plane(std::string name, Vec3 point, Vec3 normal) {
  Wall w;
  w.kind = Kind::plane;
  w.name = std::move(name);
  w.point = point;
  w.normal = (1.0 / norm(normal)) * normal;
  return w;
}

Wall Wall::polygon(std::string name, std::vector<Vec3> vertices) {
  if (vertices.size() < 3) throw std::invalid_argument("polygon wall needs >= 3 vertices");
  Wall w;
  w.kind = Kind::polygon;
  w.name = std::move(name);
  w.point = vertices[0];
  Vec3 n = cross(vertices[1] - vertices[0], vertices[2] - vertices[0]);
  w.normal = (1.0 / norm(n)) * n;
  w.vertices = std::move(vertices);
  return w;
}

Wall Wall::floor_with_hole(std::string name, double z, double x0, double x1, double y0, double y1) {
  Wall w;
  w.kind = Kind::plane_with_hole;
  w.name = std::move(name);
  w.point = {0.0, 0.0, z};
  w.normal = {0.0, 0.0, 1.0};
  w.hole_x0 = x0;
  w.hole_x1 = x1;
  w.hole_y0 = y0;
  w.hole_y1 = y1;
  return w;
}

bool Wall::closest_point(Vec3 p, Vec3& c) const {
  if (!enabled) return false;
  const double h = dot(p - point, normal);
  switch (kind) {
    case Kind::plane:
      if (h < 0.0) return false;  // one-sided: behind the plane is outside the domain
      c = p - h * normal;
      return true;
    case Kind::plane_with_hole: {
      const Vec3 q = p - h * normal;
      const bool in_x = q.x > hole_x0 && q.x < hole_x1;
      const bool in_y = q.y > hole_y0 && q.y < hole_y1;
      if (!(in_x && in_y && hole_open)) {
        if (h < 0.0) return false;
        c = q;
        return true;
      }
      // Over the hole: nearest point of the rim (the hole is a rectangle in the plane).
      const double dx0 = q.x - hole_x0, dx1 = hole_x1 - q.x;
      const double dy0 = q.y - hole_y0, dy1 = hole_y1 - q.y;
      const double m = std::min(std::min(dx0, dx1), std::min(dy0, dy1));
      c = q;
      if (m == dx0)
        c.x = hole_x0;
      else if (m == dx1)
        c.x = hole_x1;
      else if (m == dy0)
        c.y = hole_y0;
      else
        c.y = hole_y1;
      return true;
    }
    case Kind::polygon: {
      const Vec3 q = p - h * normal;
      const std::size_t n = vertices.size();
      // Edge k runs from vertex k to vertex next(k) (without `% n`, an integer division).
      const auto next = [n](std::size_t k) { return k + 1 < n ? k + 1 : 0; };
      bool inside = true;
      for (std::size_t k = 0; k < n && inside; ++k) {
        const Vec3 a = vertices[k], b = vertices[next(k)];
        inside = dot(cross(b - a, q - a), normal) >= 0.0;
      }
      if (inside) {
        c = q;
        return true;
      }
      double best = -1.0;
      for (std::size_t k = 0; k < n; ++k) {
        const Vec3 e = closest_on_segment(q, vertices[k], vertices[next(k)]);
        const Vec3 d = p - e;
        const double d2 = dot(d, d);
        if (best < 0.0 || d2 < best) {
          best = d2;
          c = e;
        }
      }
      return true;
    }
  }
  return false;
}

}  // namespace dosekit::dem
