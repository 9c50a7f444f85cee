// Shared helpers of the SPH scene tests: a scene run from TOML text into a temporary folder,
// text replacement with a check that the text was there, and the elastic biaxial specimen
// (Table 4.1 stiffness, free cap, confining boundary on every particle) the scene and
// measuring-point tests start from, and the laterally confined column of the gravity and
// pore-pressure tests.
#pragma once

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "config/config.hpp"
#include "sph/scene.hpp"
#include "sph/scenes/soil_domain.hpp"

namespace shearband::testing {

// A laterally confined column [0, width] x [0, height]: fixed base, rollers on both sides (walls
// to 1.5 height, so that a column that rises stays between them).
inline sph::scenes::SoilDomain confined_column(double width, double height) {
  using sph::geometry::Point;
  using sph::geometry::WallMode;
  sph::scenes::SoilDomain domain;
  domain.regions.push_back(
      {{Point(0, 0), Point(width, 0), Point(width, height), Point(0, height)}, 0});
  const double top = 1.5 * height;
  domain.walls.push_back({{Point(0, 0), Point(width, 0)}, WallMode::no_slip, 0.0, false, "base"});
  domain.walls.push_back(
      {{Point(width, 0), Point(width, top)}, WallMode::free_slip, 0.0, false, "right"});
  domain.walls.push_back({{Point(0, top), Point(0, 0)}, WallMode::free_slip, 0.0, false, "left"});
  return domain;
}

inline std::string output_folder(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("shearband_test_sph_" + name)).string();
}

// A file's bytes (outputs compared byte for byte).
inline std::string contents(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

inline nlohmann::json run(const std::string& text, const std::string& name) {
  Config config = Config::from_string(text, name + ".toml");
  sph::RunOptions options;
  options.directory = output_folder(name);
  options.progress = false;
  return sph::run_scene(config, options);
}

// A scene file with `section.key=value` overrides run in-process (the run loop's test stop and
// --resume are options of the run, not of the command line).
inline nlohmann::json run_file(const std::string& path, const std::vector<std::string>& overrides,
                               sph::RunOptions options) {
  Config config = Config::load(path);
  for (const std::string& assignment : overrides) config.apply_override(assignment);
  options.progress = false;
  return sph::run_scene(config, options);
}

inline std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  REQUIRE(at != std::string::npos);
  text.replace(at, from.size(), to);
  return text;
}

inline constexpr const char* kElasticBiaxial = R"(
[scene]
type = "biaxial"
[material]
model = "linear-elastic"
E = 16.64e6
nu = 0.3
density = 1530.0
[sph]
spacing = 0.005
courant = 0.2
surface_detector = false
[geometry]
width = 0.05
height = 0.1
[loading]
confining_stress = 50.0e3
cap = "free"
axial_strain = 0.004
axial_velocity = 0.05
[output]
frames = 0
plots = false
)";

// Column `name` of history.csv in `folder`, the rows of case `loading_case` (the first column).
inline std::vector<double> history_column(const std::string& folder, const std::string& name,
                                          int loading_case = 0) {
  std::ifstream in(folder + "/history.csv");
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  std::stringstream names(line);
  for (std::string cell; std::getline(names, cell, ',');) header.push_back(cell);
  const auto column = std::find(header.begin(), header.end(), name) - header.begin();
  REQUIRE(column < long(header.size()));
  std::vector<double> values;
  while (std::getline(in, line)) {
    std::vector<double> cells;
    std::stringstream row(line);
    for (std::string cell; std::getline(row, cell, ',');) cells.push_back(std::stod(cell));
    if (cells[0] == loading_case) values.push_back(cells[column]);
  }
  REQUIRE(!values.empty());
  return values;
}

// ---- the independent criterion of the rainfall scenes ----
// Lu & Godt (2008), infinite slope of angle beta with a plane at vertical depth z in unsaturated
// soil: the suction stress S_r s (Bishop's chi = S_r, thesis Eqs 6.11-6.12) adds to the normal
// effective stress of the plane,
//   FS = [c + (gamma z cos^2 beta + S_r s) tan phi] / (gamma z sin beta cos beta),
// S_r from van Genuchten's curve with S_rmin = 0, and phi, c the suction strength of thesis
// Eqs 6.69-6.72 (phi' + A' s/p_atm in degrees, c' + c_max (1 - exp(-B' s/p_atm))).
struct UnsaturatedSlopeSoil {
  double unit_weight = 0.0;
  double friction = 0.0, cohesion = 0.0;  // phi' (degrees), c' (Pa)
  double a = 0.0, b = 0.0, c_max = 0.0, p_atm = 101.0e3;
  double alpha = 0.0, n = 2.0, saturation_max = 1.0;  // van Genuchten (1/Pa, -, -)
  double angle = 45.0;                                // beta (degrees)
  // The water's weight ([hydraulics] water_weight): unit_weight is the mixture's at
  // initial_suction, and the water a wetter soil holds adds gamma_w n (S_r - S_r0). 0: none.
  double porosity = 0.0, initial_suction = 0.0;
};

inline double saturation_at(const UnsaturatedSlopeSoil& soil, double suction) {
  const double s = std::max(suction, 0.0);
  return soil.saturation_max * std::pow(1.0 + std::pow(soil.alpha * s, soil.n), 1.0 / soil.n - 1.0);
}

inline double unit_weight_at(const UnsaturatedSlopeSoil& soil, double suction) {
  const double water = 1000.0 * 9.81 * soil.porosity;
  return soil.unit_weight +
         water * (saturation_at(soil, suction) - saturation_at(soil, soil.initial_suction));
}

// FS of a plane at vertical depth z with the suction `suction` on it, under soil of mean unit
// weight `unit_weight` above it.
inline double infinite_slope_factor(const UnsaturatedSlopeSoil& soil, double depth, double suction,
                                    double unit_weight) {
  const double s = std::max(suction, 0.0);
  const double degree = M_PI / 180.0;
  const double friction = (soil.friction + soil.a * s / soil.p_atm) * degree;
  const double cohesion = soil.cohesion + soil.c_max * (1.0 - std::exp(-soil.b * s / soil.p_atm));
  const double beta = soil.angle * degree;
  const double normal = unit_weight * depth * std::cos(beta) * std::cos(beta);
  const double shear = unit_weight * depth * std::sin(beta) * std::cos(beta);
  return (cohesion + (normal + saturation_at(soil, s) * s) * std::tan(friction)) / shear;
}

// The same under soil at the plane's suction throughout.
inline double infinite_slope_factor(const UnsaturatedSlopeSoil& soil, double depth,
                                    double suction) {
  return infinite_slope_factor(soil, depth, suction, unit_weight_at(soil, suction));
}

// The suction strength of a point, as the methods of slices take it: the apparent cohesion
// c + S_r s tan phi and tan phi, at suction s.
struct UnsaturatedStrength {
  double cohesion, friction;  // Pa, tan phi
};
inline UnsaturatedStrength unsaturated_strength(const UnsaturatedSlopeSoil& soil, double suction) {
  const double s = std::max(suction, 0.0);
  const double degree = M_PI / 180.0;
  const double friction = std::tan((soil.friction + soil.a * s / soil.p_atm) * degree);
  const double cohesion = soil.cohesion + soil.c_max * (1.0 - std::exp(-soil.b * s / soil.p_atm));
  return {cohesion + saturation_at(soil, s) * s * friction, friction};
}

// Bishop's simplified method of slices (Bishop 1955) on circles, for a slope whose ground
// y = surface(x) descends towards +x between walls at x_min and x_max above a base at y_min, and
// whose suction field is suction(x, y): the factor balances the moments about the centre with
// the slices' vertical equilibrium, F = sum[(c_a b + W tan phi) / m] / sum W sin(alpha), m =
// cos(alpha) (1 + tan(alpha) tan(phi) / F), c_a the apparent cohesion of the slice's base and W
// its weight, the unit weight at each point's suction (unit_weight_at). alpha is positive where
// the base dips towards the toe (left of the centre: the slope descends towards +x).
struct SlopeSection {
  std::function<double(double)> surface;
  std::function<double(double, double)> suction;
  double x_min = 0.0, x_max = 0.0, y_min = 0.0;
};
// The factor of one circle, or NaN when it leaves the section, drives nothing, or is nowhere
// `minimum_depth` below the ground.
inline double bishop_factor(const UnsaturatedSlopeSoil& soil, const SlopeSection& section,
                            double xc, double yc, double radius, double minimum_depth,
                            int slices = 20) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto base = [&](double x) {
    return yc - std::sqrt(std::max(radius * radius - (x - xc) * (x - xc), 0.0));
  };
  // Where the circle is below the ground (sampled), and how deep it goes.
  const int samples = 400;
  double entry = nan, exit = nan, deepest = 0.0;
  for (int k = 0; k <= samples; ++k) {
    const double x = xc - radius + 2.0 * radius * k / samples;
    const double depth = section.surface(x) - base(x);
    if (depth <= 0.0) continue;
    if (std::isnan(entry)) entry = x;
    exit = x;
    deepest = std::max(deepest, depth);
  }
  if (std::isnan(entry) || deepest < minimum_depth) return nan;
  if (entry < section.x_min || exit > section.x_max || yc - radius < section.y_min) return nan;
  const double width = (exit - entry) / slices;
  struct Slice {
    double weight, alpha;
    UnsaturatedStrength strength;
  };
  std::vector<Slice> parts;
  double driving = 0.0;
  for (int k = 0; k < slices; ++k) {
    const double x = entry + (k + 0.5) * width, bottom = base(x), top = section.surface(x);
    if (top <= bottom) continue;
    const int layers = 6;
    double weight = 0.0;
    for (int j = 0; j < layers; ++j) {
      const double y = bottom + (j + 0.5) * (top - bottom) / layers;
      weight += unit_weight_at(soil, section.suction(x, y)) * (top - bottom) / layers * width;
    }
    const double alpha = std::asin((xc - x) / radius);
    parts.push_back({weight, alpha, unsaturated_strength(soil, section.suction(x, bottom))});
    driving += weight * std::sin(alpha);
  }
  if (!(driving > 0.0)) return nan;
  double factor = 1.0;
  for (int iteration = 0; iteration < 100; ++iteration) {
    double resisting = 0.0;
    for (const Slice& slice : parts) {
      const double m =
          std::cos(slice.alpha) * (1.0 + std::tan(slice.alpha) * slice.strength.friction / factor);
      resisting += (slice.strength.cohesion * width + slice.weight * slice.strength.friction) / m;
    }
    const double next = resisting / driving;
    const bool converged = std::abs(next - factor) < 1e-9 * next;
    factor = next;
    if (converged) break;
  }
  return factor;
}

// The smallest factor over a grid of centres (x in [x0, x1], y in [y0, y1], `centres` steps
// each) and radii (steps of `radius_step` up to the base).
struct CircleGrid {
  double x0, x1, y0, y1;
  int centres = 24;
  double radius_step = 0.25;
};
inline double smallest_bishop_factor(const UnsaturatedSlopeSoil& soil, const SlopeSection& section,
                                     const CircleGrid& grid, double minimum_depth) {
  double smallest = INFINITY;
  for (int i = 0; i <= grid.centres; ++i) {
    const double xc = grid.x0 + (grid.x1 - grid.x0) * i / grid.centres;
    for (int j = 0; j <= grid.centres; ++j) {
      const double yc = grid.y0 + (grid.y1 - grid.y0) * j / grid.centres;
      for (double radius = grid.radius_step; yc - radius >= section.y_min;
           radius += grid.radius_step) {
        const double factor = bishop_factor(soil, section, xc, yc, radius, minimum_depth);
        if (factor < smallest) smallest = factor;
      }
    }
  }
  return smallest;
}

}  // namespace shearband::testing
