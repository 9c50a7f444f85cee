// Measures of a collapsed soil mass (granular column collapse, slope run-out), from the soil
// particle positions of a frame. The ground (floor) is y = floor and the back wall x = wall_x;
// the mass spreads from it towards +x (direction +1) or towards -x (direction -1, the mirror
// image: every length below is then measured from wall_x towards -x).
//
// Ejected particles: the deposit is the largest connected cluster of particles linked when
// closer than link_factor dx (1.5 dx: the diagonal of the lattice is 1.41 dx, so an undisturbed
// lattice is one cluster, and a particle separated by a gap of one empty cell is cut off). The
// front, heights and profile use that cluster only.
//
// A particle stands for a cell of side dx, so positions are measured at the cell's outer edge:
// the front is the largest x + dx/2, heights are y + dx/2 - floor. An undeformed column of
// width L0 and height H0 on the lattice then has front L0, run-out 0 and final height H0.
//
// The front at a thickness t: the last particle's position follows a tip one to three particles
// thick and does not converge with dx, while where the final surface comes down through a fixed
// height does (docs/slopes.md, "Run-out against the particle spacing: flow rule, initial stress
// and kernel support (measured)"). It is read on the surface profile, linear between the centres
// of consecutive columns, as scripts/column-collapse-runout-study.sh reads it, so the two agree.
#pragma once

#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "sph/geometry/polygon.hpp"

namespace shearband::sph::analysis {

using geometry::Point;

struct DepositFrame {
  double spacing = 0.0;      // dx of the initial lattice
  double wall_x = 0.0;       // the back wall the column stood against
  double floor = 0.0;        // y of the ground
  double link_factor = 1.5;  // clustering distance in dx
  int direction = 1;         // +1: spreading towards +x from wall_x; -1: towards -x
  double thickness = 0.0;    // height above the floor of the front at a thickness; 0: not read
};

// Indices of the largest cluster (ties: the one holding the lowest index), ascending.
std::vector<int> main_deposit(const std::vector<Point>& positions, double link_length);

struct ProfilePoint {
  double x = 0.0;       // centre of a column of width dx starting at wall_x
  double height = 0.0;  // highest y + dx/2 - floor in that column
};

// Free-surface profile by columns of width dx from wall_x, of the given particles; columns
// without particles are left out.
std::vector<ProfilePoint> surface_profile(const std::vector<Point>& positions,
                                          const std::vector<int>& members,
                                          const DepositFrame& frame);

// The x at which a profile (ascending x) last comes down through `thickness` going in
// `direction`: from the furthest point at least that high, linear towards the next point
// beyond it, or that point's x when none is beyond. NaN when no point is that high.
double surface_crossing(const std::vector<ProfilePoint>& profile, double thickness, int direction);

struct CollapseMeasures {
  double front = 0.0;           // furthest cell edge of the deposit from wall_x
  double runout = 0.0;          // front - initial width (issue 17, DESIGN.md §4 `runout`)
  double final_height = 0.0;    // highest point of the deposit above the floor (`final_height`)
  double height_at_wall = 0.0;  // height of the column next to the wall
  // The front where the surface comes down through frame.thickness, from wall_x, and that minus
  // the initial width; NaN when the deposit is nowhere that thick or the thickness is not read.
  double front_at_thickness = NAN;
  double runout_at_thickness = NAN;
  std::size_t deposit_count = 0, ejected_count = 0;
  int direction = 1;  // the frame's: +1 spreading towards +x, -1 towards -x
  std::vector<ProfilePoint> profile;
};

// final_height is the maximum height of the deposit, as Lube et al. (2005) and
// Nguyen-Bui-Fukagawa define H_f (for a column against a wall, where the top stays: at the
// wall for a < 0.65-1.15); height_at_wall is reported besides.
CollapseMeasures measure_collapse(const std::vector<Point>& positions, double initial_width,
                                  const DepositFrame& frame);

// The measures of a deposit whose spreading direction is not known beforehand (a general scene,
// a slope whose toe may face either way): both directions from the initial extent
// [low, high] (cell edges of the deposit at t = 0), the one whose front advanced further
// (ties: +x). front is then the distance of the leading edge from the initial trailing edge,
// runout = front - (high - low).
CollapseMeasures measure_spreading(const std::vector<Point>& positions, double low, double high,
                                   DepositFrame frame);

// The initial extent [low, high] of the main deposit along x, at cell edges.
std::pair<double, double> deposit_extent(const std::vector<Point>& positions,
                                         const DepositFrame& frame);

// Largest displacement magnitude.
double max_displacement(const std::vector<Point>& displacements);

// "x,height" header and one line per point, full precision.
std::string profile_csv(const std::vector<ProfilePoint>& profile);

}  // namespace shearband::sph::analysis
