// Bed files (`x_m,y_m,z_m,d_m`, shared with LIGGGHTS exports) and VTK frames for ParaView.
#pragma once

#include <string>
#include <vector>

#include "dosekit/dem/case/scenario/hopper.hpp"
#include "dosekit/dem/engine/particles.hpp"

namespace dosekit::dem {

/// Throws std::runtime_error naming the file and line on a bad row.
std::vector<Grain> read_bed_csv(const std::string& path);
void write_bed_csv(const std::string& path, const std::vector<Grain>& bed);
/// Legacy-VTK polydata: points, radius, velocity, id of the active grains.
void write_vtk(const std::string& path, const Particles& p);

}  // namespace dosekit::dem
