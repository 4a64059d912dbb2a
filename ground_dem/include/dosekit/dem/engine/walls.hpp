// Walls: infinite planes, finite convex polygons (triangles, rectangles, ...), and a plane
// with a rectangular hole (flat silo bottom). Any wall can be switched off (the gate).
#pragma once

#include <string>
#include <vector>

#include "dosekit/dem/engine/vec3.hpp"

namespace dosekit::dem {

struct Wall {
  enum class Kind { plane, polygon, plane_with_hole };
  Kind kind = Kind::plane;
  std::string name;            ///< "gate", "side-x+", ... (for messages and VTK)
  Vec3 point;                  ///< a point of the plane
  Vec3 normal;                 ///< unit normal; for a plane it points into the domain
  std::vector<Vec3> vertices;  ///< polygon: convex, in order, coplanar
  double hole_x0 = 0, hole_x1 = 0, hole_y0 = 0, hole_y1 = 0;  ///< plane_with_hole (normal +z)
  bool hole_open = true;  ///< plane_with_hole: false = the hole is shut (silo gate)
  bool enabled = true;

  static Wall plane(std::string name, Vec3 point, Vec3 normal);
  static Wall polygon(std::string name, std::vector<Vec3> vertices);
  static Wall floor_with_hole(std::string name, double z, double x0, double x1, double y0,
                              double y1);

  /// Closest point of the wall to `p`; returns false when the wall cannot touch p
  /// (disabled, or p behind an infinite plane by more than nothing).
  [[nodiscard]] bool closest_point(Vec3 p, Vec3& c) const;
};

/// Closest point to p on the segment [a, b].
Vec3 closest_on_segment(Vec3 p, Vec3 a, Vec3 b);

}  // namespace dosekit::dem
