#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "world/mesh.h"
#include "world/turned_box.h"

namespace uavrhc {

/// Areas on one horizontal plane, from a raster of square cells sampled at their centres.
struct AltitudeCoverage {
  double z = 0.0;
  double cell_m = 0.0;
  double region_m2 = 0.0;     ///< the region's area on the plane
  double solid_m2 = 0.0;      ///< real solid on the plane: buildings' cross-sections and the
                              ///< ground under the terrain surface
  double enclosed_m2 = 0.0;   ///< air no vehicle outside reaches (raster_at_z): not free air
  double free_air_m2 = 0.0;   ///< region minus solid minus enclosed air
  double blocked_m2 = 0.0;    ///< free air inside some box (box area outside every real solid)
  double uncovered_m2 = 0.0;  ///< real solid in no box
  double blocked_fraction() const { return free_air_m2 > 0 ? blocked_m2 / free_air_m2 : 0.0; }
  double uncovered_fraction() const { return solid_m2 > 0 ? uncovered_m2 / solid_m2 : 0.0; }
};

/// The raster behind measure_at_z(): cell (i, j) is at index j * nx + i, its centre at
/// region.min() + ((i + 0.5) cell_m, (j + 0.5) cell_m).
struct AltitudeRaster {
  int nx = 0, ny = 0;
  double cell_m = 0.0;
  std::vector<std::uint8_t> solid;     ///< 1: the cell's centre is real solid on the plane
  std::vector<std::uint8_t> enclosed;  ///< 1: the cell's centre is enclosed air (not solid)
  std::vector<std::uint8_t> boxed;     ///< 1: the cell's centre is in some box
};

/// Cells a raster may have at most (raster_at_z() throws Error above it). Measured: Den
/// Haag's whole tile at 0.1 m, 5.8 * 10^7 cells, peaks at 360 MB, so 4 * 10^8 is some 2.5 GB.
inline constexpr double kMaxRasterCells = 4e8;
/// Cells of the raster over `region` at `cell_m` (as raster_at_z() lays it out).
double raster_cells(const Eigen::AlignedBox3d& region, double cell_m);

/// The rasters measure_at_z() counts (see there). Enclosed air: a connected part of the
/// plane's cells that are not solid (by their four neighbours) that touches no edge of the
/// region and has a building's triangle above every one of its cells, such as a hollow
/// building's inside under its roof. A vehicle outside reaches none of it, so it is not free
/// air; a courtyard open to the sky in any cell is free air. A plane's approximation of
/// reachability: air reached only through openings above or below the plane (and under a
/// roof) counts as enclosed.
AltitudeRaster raster_at_z(const std::vector<Building>& buildings,
                           const std::vector<Eigen::AlignedBox3d>& boxes,
                           const Eigen::AlignedBox3d& region, double z, double cell_m);
/// The same for turned boxes (a cell is boxed when its centre is in a box, in the box's frame).
AltitudeRaster raster_at_z(const std::vector<Building>& buildings,
                           const std::vector<TurnedBox>& boxes, const Eigen::AlignedBox3d& region,
                           double z, double cell_m);

/// Measures boxes against the real triangles on the plane z = `z` over `region` (x, y), with
/// a raster of `cell_m` cells. Independent of the covers' own code: each building is split
/// into connected components (shared vertex positions); the closed components whose every edge
/// is used as often in each direction are cut by the plane together and filled scanline by
/// scanline where the winding number is not 0 (overlapping parts form their union, an inner
/// shell wound inwards is a cavity); a closed component wound inconsistently is filled
/// even-odd on its own; an open one counts where one of its triangles lies above the point and
/// the building's base below it; terrain counts where its surface lies above the point.
AltitudeCoverage measure_at_z(const std::vector<Building>& buildings,
                              const std::vector<Eigen::AlignedBox3d>& boxes,
                              const Eigen::AlignedBox3d& region, double z, double cell_m);
AltitudeCoverage measure_at_z(const std::vector<Building>& buildings,
                              const std::vector<TurnedBox>& boxes,
                              const Eigen::AlignedBox3d& region, double z, double cell_m);

}  // namespace uavrhc
