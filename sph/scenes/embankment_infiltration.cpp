// The `embankment-infiltration` scene (thesis §6.4.2, Table 6.2, Figs 6.6-6.10; the Shirasu-sand
// experiment calibrated by Xiong et al. 2014; issue "Unsaturated soil in SPH"): water soaks from
// the horizontal top of a small embankment into soil at a uniform suction. The run, its cases and
// outputs are the rainfall scenes' (rain_scene.hpp); the "affusion" is their rain, a suction held
// on the top row of particles of the crest. The soil is elastic during the infiltration (§6.4.2),
// so the rain case never fails and the run-out case is only the rain scenes' second case.
//
// The section, read from the text (Fig 6.6 is not in it): "1.8 m length, 1.4 m width and 0.8 m
// depth and 45° side slope", 1980 particles at 2 cm, i.e. 0.79 m2. Two sections fit that area:
//
//   symmetric = false (the default)           symmetric = true
//   side  crest                                      crest
//    |__________                                   ________
//    |          \  face (45 deg)                   /        \  .
//    |           \                               /          \ .
//    |____________\ floor                       /____________\ .
//    0    0.6     1.4 m                         0    0.2      1.8 m (base)
//
// The default takes 1.8 m as the box's length out of the section's plane (a 2D section has no
// use for it), 1.4 m as the section's width at the base and 0.8 m as its height: a crest 0.6 m
// long against a vertical side, and one 45 deg face (0.80 m2). "The bottom and side of the
// sample are impermeable" names one side, which this section has and the symmetric one (base
// 1.8 m, crest 0.2 m, two faces, 0.80 m2) has not. Both are built; the second is
// `symmetric = true` with `crest_length = 0.2`.
//
// Hydraulic conditions: the floor and the side are impermeable walls; the faces are open
// surfaces, impermeable to the liquid (terms/seepage.hpp: the air is passive at p_a = 0, and
// water leaves an unsaturated face only through a seepage face, which the 2 kPa of the affusion
// never makes). With [hydraulics] air = "flowing" the crest and the face are open to the air
// (rain_scene.cpp vents the free surface) and the floor and the side are closed to it. Mechanically
// the floor is no-slip and the side free-slip (a smooth box side).
//
// [geometry] keys: height (0.8 m), crest_length (0.6 m), slope_angle (45 deg), symmetric
// (false). Sensors (history.csv suction_<name>): under the crest's centre line at depths of a
// quarter, a half and three quarters of the height (crest_quarter, crest_half, crest_deep) and
// under the middle of the face, halfway between it and the floor (face). front_depth: the
// S_r = 0.55 crossing (halfway between the thesis' 38 % and 70 %) along the lattice column next
// to the side (symmetric: the centre line), the line along which the flow is one-dimensional
// until the front feels the face (tests/sph/test_embankment_infiltration.cpp).
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>

#include "sph/scenes/rain_scene.hpp"
#include "sph/scenes/scene_support.hpp"

namespace shearband::sph {

namespace {
using geometry::Point;

struct EmbankmentGeometry {
  double height = 0.8;        // of the crest above the floor (m)
  double crest_length = 0.6;  // of the horizontal top (m)
  double slope_angle = 45.0;  // of the face(s) (degrees)
  bool symmetric = false;     // two faces; false: one face and a vertical side at x = 0

  double face_run() const { return height / std::tan(slope_angle * M_PI / 180.0); }
  double crest_start() const { return symmetric ? face_run() : 0.0; }
  double crest_end() const { return crest_start() + crest_length; }
  double base() const { return crest_end() + face_run(); }
  double area() const { return height * (crest_length + (symmetric ? 1.0 : 0.5) * face_run()); }
  // The vertical line the front is measured along: the crest's centre line (symmetric; next to
  // the side the scene takes the first lattice column).
  double column() const { return 0.5 * (crest_start() + crest_end()); }
};

EmbankmentGeometry read_geometry(Config& config, const PhysicsSettings& physics) {
  ConfigSection section = config.section_or_empty("geometry");
  EmbankmentGeometry g;
  g.height = section.number_or("height", g.height, Range::positive());
  g.crest_length = section.number_or("crest_length", g.crest_length, Range::positive());
  g.slope_angle = section.number_or("slope_angle", g.slope_angle, Range::open(0.0, 90.0));
  g.symmetric = section.boolean_or("symmetric", g.symmetric);
  require_kernel_room(section, "height", g.height, physics);
  require_kernel_room(section, "crest_length", g.crest_length, physics);
  return g;
}

RainDomain embankment_domain(const EmbankmentGeometry& g, const PhysicsSettings& physics) {
  RainDomain domain;
  domain.scene = "embankment-infiltration";
  domain.title = "embankment infiltration (thesis 6.4.2)";
  std::ostringstream text;
  text << std::setprecision(17) << " H=" << g.height << " crest=" << g.crest_length
       << " angle=" << g.slope_angle << " symmetric=" << g.symmetric;
  domain.description = text.str();
  const double dx = physics.spacing;
  const double layers = std::ceil(2.0 * physics.smoothing_ratio) + 1.0;
  const double margin = layers * dx;  // the floor runs a kernel support past the toes
  const Point crest_start(g.crest_start(), g.height), crest_end(g.crest_end(), g.height);
  const Point toe(g.base(), 0.0);
  geometry::WallPolyline floor;
  floor.name = "floor";
  domain.domain.regions.push_back(
      geometry::Polygon{{Point(0.0, 0.0), toe, crest_end, crest_start}, 0});
  if (g.symmetric) {
    floor.points = {Point(-margin, 0.0), Point(toe.x() + margin, 0.0)};
    domain.domain.walls = {floor};
  } else {
    floor.points = {Point(0.0, 0.0), Point(toe.x() + margin, 0.0)};
    geometry::WallPolyline side;  // soil on the left going down: x > 0
    side.name = "side";
    side.mode = geometry::WallMode::free_slip;
    side.points = {Point(0.0, g.height + margin), Point(0.0, 0.0)};
    domain.domain.walls = {floor, side};
  }
  domain.wall_hydraulics.assign(domain.domain.walls.size(), terms::WallHydraulics{});
  // The affusion on the horizontal top only (§6.4.2: "the top layer of SPH particles on the
  // horizontal upper surface").
  domain.rain_depth = [g](const Point& p) {
    if (p.x() < g.crest_start() || p.x() > g.crest_end()) {
      return std::numeric_limits<double>::infinity();
    }
    return g.height - p.y();
  };
  const double centre = 0.5 * (g.crest_start() + g.crest_end());
  domain.deep = [g](const Point& p) {
    return p.x() >= g.crest_start() && p.x() <= g.crest_end() && p.y() < 0.25 * g.height;
  };
  // One lattice column: the one whose cell holds the measuring line (half-open, so that a line
  // on a cell edge takes one column, not two).
  const double column = g.symmetric ? g.column() : 0.5 * dx;
  domain.front_column = [column, dx](const Point& p) {
    return p.x() - column >= -0.5 * dx && p.x() - column < 0.5 * dx;
  };
  domain.front_saturation = 0.55;
  const double face_middle = g.crest_end() + 0.5 * g.face_run();
  domain.measuring_points = {{"crest_quarter", Point(centre, 0.75 * g.height)},
                             {"crest_half", Point(centre, 0.5 * g.height)},
                             {"crest_deep", Point(centre, 0.25 * g.height)},
                             {"face", Point(face_middle, 0.25 * g.height)}};
  domain.figure_box = Eigen::AlignedBox2d(Eigen::Vector2d(-0.05, -0.05),
                                          Eigen::Vector2d(toe.x() + 0.05, 1.1 * g.height));
  const double walls =
      layers * (g.base() + 2.0 * margin + (g.symmetric ? 0.0 : g.height + margin)) / dx;
  domain.estimated_particles =
      static_cast<std::size_t>(g.area() / (dx * dx) + walls + 4.0 * layers * layers);
  domain.runout = RunoutMeasure::largest_x_displacement;
  domain.summary_keys = {{"height", g.height},           {"crest_length", g.crest_length},
                         {"slope_angle", g.slope_angle}, {"symmetric", g.symmetric},
                         {"base_length", g.base()},      {"section_area", g.area()},
                         {"thesis_particles", 1980}};
  return domain;
}
}  // namespace

nlohmann::json run_embankment_infiltration(Config& config, const RunOptions& options) {
  RainSpec spec = read_rain_spec(config, "embankment-infiltration");
  const EmbankmentGeometry geometry = read_geometry(config, spec.physics);
  config.reject_unknown();
  RainDomain domain = embankment_domain(geometry, spec.physics);
  return run_rain_scene(std::move(spec), std::move(domain), options);
}

}  // namespace shearband::sph
