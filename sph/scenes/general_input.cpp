// The `general` scene file (general_scene.hpp, docs/slopes.md "The general scene"): [[region]]
// polygons (closed rings) or [particles] file = CSV of x,y,region, each region with its own
// material (an inline table, [region.material], or the name of a [materials.NAME] table),
// [[wall]] polylines, [initial_stress], [analysis] and [output] snapshots. Every check is made
// here, before anything is built: a bad file exits 2 naming the file, line and key.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <map>
#include <set>
#include <sstream>

#include "core/errors.hpp"
#include "models/model_factory.hpp"
#include "sph/analysis/geostatic_stress.hpp"
#include "sph/scenes/general_scene.hpp"
#include "sph/scenes/scene_support.hpp"

namespace shearband::sph {

namespace {
using geometry::Point;
using geometry::Polygon;
using geometry::WallMode;

struct RegionInput {
  std::string name;
  Polygon polygon;
  std::string where;  // file:line of the polygon, for the overlap message
};

std::vector<Point> points_of(ConfigSection& section, const char* key) {
  std::vector<Point> points;
  for (const auto& row : section.number_rows(key, 2)) points.emplace_back(row[0], row[1]);
  return points;
}

// A closed ring: the last point repeats the first; the polygon keeps the others.
Polygon read_polygon(ConfigSection& region, int index) {
  std::vector<Point> ring = points_of(region, "polygon");
  if (ring.size() < 4 || ring.back() != ring.front()) {
    std::ostringstream found;
    found << ring.size() << " points";
    if (!ring.empty()) {
      found << ", the last (" << ring.back().x() << ", " << ring.back().y() << ") not the first ("
            << ring.front().x() << ", " << ring.front().y() << ")";
    }
    region.fail("polygon",
                "expected a closed ring of at least 3 corners (the last point repeating the "
                "first), found " +
                    found.str());
  }
  ring.pop_back();
  Polygon polygon{ring, index};
  geometry::validate(polygon, region.where("polygon") + ": " + region.name() + ".polygon");
  return polygon;
}

// The region's model and density: `material` is a table (inline or [region.material]) or the
// name of a [materials] table; two regions naming one table share its model.
GeneralMaterial read_material(Config& config, ConfigSection& region, const std::string& name,
                              std::map<std::string, GeneralMaterial>& named) {
  ConfigSection integration = config.section_or_empty("integration");
  if (region.is_table("material")) {
    ConfigSection material = region.table("material");
    std::shared_ptr<const Model> model = make_model(material, integration);
    return {name, model, material.number("density", Range::positive())};
  }
  if (!region.has("material")) {
    region.fail("material",
                "missing; expected a material table ([" + region.name() +
                    ".material] or material = {model = ...}) or the name of a [materials] table");
  }
  const std::string key = region.text("material");
  if (auto found = named.find(key); found != named.end()) return found->second;
  std::string known;
  if (config.has_section("materials")) {
    ConfigSection materials = config.section("materials");
    if (materials.is_table(key)) {
      ConfigSection material = materials.table(key);
      std::shared_ptr<const Model> model = make_model(material, integration);
      GeneralMaterial entry{key, model, material.number("density", Range::positive())};
      named.emplace(key, entry);
      return entry;
    }
  }
  region.fail("material", "expected a table [materials." + key + "] for the material named \"" +
                              key + "\", found none");
}

double read_earth_pressure(ConfigSection& region, const Model& model) {
  return region.number_or("earth_pressure_coefficient",
                          analysis::elastic_earth_pressure_coefficient(model.elastic().poisson()),
                          Range::non_negative());
}

WallMode read_wall_mode(ConfigSection& wall, double& friction) {
  const std::string type = wall.choice("type", {"no-slip", "free-slip", "frictional"});
  if (type == "frictional") {
    friction = wall.number("friction", Range::non_negative());
    return WallMode::frictional;
  }
  if (wall.has("friction")) {
    wall.fail("friction",
              "a friction coefficient needs type = \"frictional\", found type = \"" + type + "\"");
  }
  return type == "no-slip" ? WallMode::no_slip : WallMode::free_slip;
}

// Walls may be written in either direction: the soil particle nearest to the polyline decides
// its soil side, and the points are reversed when that particle is on the right.
void orient(geometry::WallPolyline& wall, const std::vector<Point>& soil) {
  double best = INFINITY, side = 1.0;
  for (const Point& p : soil) {
    for (std::size_t k = 0; k + 1 < wall.points.size(); ++k) {
      const Point &a = wall.points[k], &b = wall.points[k + 1];
      const double d = geometry::distance_to_segment(p, a, b);
      if (d < best) {
        best = d;
        side = geometry::cross(b - a, p - a);
      }
    }
  }
  if (side < 0.0) std::reverse(wall.points.begin(), wall.points.end());
}

std::vector<geometry::WallPolyline> read_walls(Config& config, const std::vector<Point>& soil) {
  std::vector<geometry::WallPolyline> walls;
  std::vector<ConfigSection> sections = config.section_array("wall");
  for (std::size_t k = 0; k < sections.size(); ++k) {
    ConfigSection& section = sections[k];
    geometry::WallPolyline wall;
    wall.name = section.text_or("name", "wall " + std::to_string(k + 1));
    wall.points = points_of(section, "points");
    wall.mode = read_wall_mode(section, wall.friction_coefficient);
    wall.removable = section.boolean_or("gate", false);
    geometry::validate(wall, section.where("points") + ": " + section.name() + ".points");
    orient(wall, soil);
    walls.push_back(std::move(wall));
  }
  return walls;
}

std::string trimmed(const std::string& text) {
  const auto begin = text.find_first_not_of(" \t\r");
  if (begin == std::string::npos) return "";
  return text.substr(begin, text.find_last_not_of(" \t\r") - begin + 1);
}

std::vector<std::string> fields_of(const std::string& line) {
  std::vector<std::string> fields;
  std::stringstream stream(line);
  for (std::string field; std::getline(stream, field, ',');) fields.push_back(trimmed(field));
  if (!line.empty() && line.back() == ',') fields.push_back("");
  return fields;
}

double csv_number(const std::string& text, const std::string& where, const char* column) {
  std::size_t used = 0;
  double value = 0.0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || !std::isfinite(value)) {
    throw InputError(where + ": column " + column + ": expected a finite number, found \"" + text +
                     "\"");
  }
  return value;
}

// x,y,region rows; region is a [[region]] name or its number (1-based). One particle per
// lattice cell of spacing dx.
std::vector<geometry::SoilParticle> read_particle_file(const std::string& path,
                                                       const std::vector<std::string>& regions,
                                                       double spacing) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open the particle file");
  std::string line;
  long number = 0;
  bool header = false;
  const geometry::Lattice lattice{spacing, Point::Zero()};
  std::map<std::pair<long, long>, long> cells;
  std::vector<geometry::SoilParticle> particles;
  while (std::getline(in, line)) {
    ++number;
    const std::string where = path + ":" + std::to_string(number);
    if (trimmed(line).empty() || trimmed(line)[0] == '#') continue;
    const std::vector<std::string> fields = fields_of(line);
    if (!header) {
      if (fields != std::vector<std::string>{"x", "y", "region"}) {
        throw InputError(where + ": expected the header x,y,region, found \"" + trimmed(line) +
                         "\"");
      }
      header = true;
      continue;
    }
    if (fields.size() != 3) {
      throw InputError(where + ": expected 3 fields x,y,region, found " +
                       std::to_string(fields.size()));
    }
    geometry::SoilParticle particle;
    particle.position = {csv_number(fields[0], where, "x"), csv_number(fields[1], where, "y")};
    const auto named = std::find(regions.begin(), regions.end(), fields[2]);
    if (named != regions.end()) {
      particle.region = static_cast<int>(named - regions.begin());
    } else {
      char* end = nullptr;
      const long index = std::strtol(fields[2].c_str(), &end, 10);
      if (fields[2].empty() || *end != '\0' || index < 1 ||
          index > static_cast<long>(regions.size())) {
        std::string names;
        for (const auto& name : regions) names += (names.empty() ? "" : ", ") + name;
        throw InputError(where + ": column region: expected a [[region]] name (" + names +
                         ") or number 1-" + std::to_string(regions.size()) + ", found \"" +
                         fields[2] + "\"");
      }
      particle.region = static_cast<int>(index - 1);
    }
    particle.column = lattice.column(particle.position.x());
    particle.row = lattice.row(particle.position.y());
    const auto [cell, added] = cells.emplace(std::make_pair(particle.column, particle.row), number);
    if (!added) {
      throw InputError(where + ": expected one particle per cell of spacing " +
                       std::to_string(spacing) + " m, found a second one in the cell of line " +
                       std::to_string(cell->second));
    }
    particles.push_back(particle);
  }
  if (!header) throw InputError(path + ": expected the header x,y,region, found an empty file");
  if (particles.empty()) throw InputError(path + ": expected particle rows, found none");
  return particles;
}

// The control point: the highest corner of the soil (the rightmost of the highest), the crest
// edge of a slope whose face descends to the right.
Point default_control_point(const std::vector<Point>& corners) {
  Point best = corners.front();
  for (const Point& p : corners) {
    if (p.y() > best.y() || (p.y() == best.y() && p.x() > best.x())) best = p;
  }
  return best;
}

std::string describe(const GeneralSpec& spec) {
  std::ostringstream text;
  text << std::setprecision(17) << "regions=";
  for (const auto& region : spec.domain.regions) {
    for (const Point& p : region.vertices) text << p.x() << ' ' << p.y() << ';';
    text << '|';
  }
  text << " points=" << spec.domain.points.size() << " walls=";
  for (const auto& wall : spec.domain.walls) {
    for (const Point& p : wall.points) text << p.x() << ' ' << p.y() << ';';
    text << static_cast<int>(wall.mode) << ':' << wall.friction_coefficient
         << (wall.removable ? "g" : "") << '|';
  }
  text << " initial=" << static_cast<int>(spec.domain.initial_stress);
  for (double k0 : spec.domain.earth_pressure_coefficients) text << ' ' << k0;
  return text.str();
}

void check_overlaps(const std::vector<RegionInput>& regions) {
  for (std::size_t a = 0; a < regions.size(); ++a)
    for (std::size_t b = a + 1; b < regions.size(); ++b)
      if (geometry::overlap(regions[a].polygon, regions[b].polygon)) {
        throw InputError(regions[b].where + ": region \"" + regions[b].name +
                         "\": expected regions that share at most edges, found an overlap with "
                         "region \"" +
                         regions[a].name + "\" (" + regions[a].where + ")");
      }
}

GeneralSpec read_spec(Config& config) {
  GeneralSpec spec;
  ConfigSection scene = config.section("scene");
  scene.choice("type", {"general"});
  scene.integer_or("dimension", 2, 2, 2);
  std::vector<ConfigSection> sections = config.section_array("region");
  if (sections.empty()) {
    throw InputError(config.source_name() +
                     ": expected at least one [[region]] (a soil polygon and its material), "
                     "found none");
  }
  const bool from_file = config.has_section("particles");
  std::vector<RegionInput> regions;
  std::vector<std::string> names;
  std::vector<double> k0;
  std::map<std::string, GeneralMaterial> named;
  for (std::size_t k = 0; k < sections.size(); ++k) {
    ConfigSection& section = sections[k];
    RegionInput region;
    region.name = section.text_or("name", "region " + std::to_string(k + 1));
    if (std::find(names.begin(), names.end(), region.name) != names.end()) {
      section.fail("name", "expected a name no other region has, found \"" + region.name + "\"");
    }
    GeneralMaterial material = read_material(config, section, region.name, named);
    k0.push_back(read_earth_pressure(section, *material.model));
    if (from_file && section.has("polygon")) {
      section.fail("polygon",
                   "expected no polygon when [particles] file gives the soil, found one");
    }
    if (!from_file) {
      region.polygon = read_polygon(section, static_cast<int>(k));
      region.where = section.where("polygon");
    }
    names.push_back(region.name);
    regions.push_back(region);
    spec.materials.push_back(std::move(material));
  }
  if (!from_file) check_overlaps(regions);

  double density = INFINITY;
  for (const auto& material : spec.materials) density = std::min(density, material.density);
  ConfigSection sph = config.section("sph");
  spec.physics = read_sph_physics(sph, density, 2);
  spec.physics.reorder_every = read_reorder_every(sph);
  if (!spec.physics.gravity.enabled) {
    sph.fail("gravity", "the general scene is under gravity: expected true, found false");
  }
  spec.physics.damping.enabled = false;

  std::vector<Point> soil, corners;
  if (from_file) {
    ConfigSection particles = config.section("particles");
    spec.domain.points = read_particle_file(
        particles.input_file("file", "a CSV file of x, y, region"), names, spec.physics.spacing);
    for (const auto& particle : spec.domain.points) soil.push_back(particle.position);
    corners = soil;
  } else {
    for (const auto& region : regions) spec.domain.regions.push_back(region.polygon);
    const geometry::Lattice lattice{spec.physics.spacing, Point::Zero()};
    for (const auto& particle : geometry::fill_regions(spec.domain.regions, lattice)) {
      soil.push_back(particle.position);
    }
    if (soil.empty()) {
      sph.fail("spacing", "expected a spacing that puts particles inside the regions, found " +
                              std::to_string(spec.physics.spacing) + " m");
    }
    for (const auto& region : regions) {
      corners.insert(corners.end(), region.polygon.vertices.begin(), region.polygon.vertices.end());
    }
  }
  spec.domain.walls = read_walls(config, soil);

  ConfigSection initial = config.section_or_empty("initial_stress");
  const bool k0_start = initial.choice_or("type", "k0", {"k0", "gravity"}) == "k0";
  spec.domain.initial_stress = k0_start ? scenes::InitialStress::k0 : scenes::InitialStress::none;
  if (spec.materials.size() == 1 && !from_file) {
    spec.domain.earth_pressure_coefficient = k0.front();
  } else {
    for (const auto& material : spec.materials) spec.domain.densities.push_back(material.density);
    spec.domain.earth_pressure_coefficients = k0;
  }

  double low = INFINITY, high = -INFINITY;
  for (const Point& p : corners) {
    low = std::min(low, p.y());
    high = std::max(high, p.y());
  }
  read_general_analysis(config, spec, std::max(high - low, spec.physics.spacing));
  ConfigSection analysis = config.section("analysis");
  spec.control_point = default_control_point(corners);
  if (analysis.has("control_point")) {
    const std::vector<double> point = analysis.numbers("control_point", Range::any());
    if (point.size() != 2) {
      analysis.fail("control_point",
                    "expected [x, y], found " + std::to_string(point.size()) + " numbers");
    }
    spec.control_point = {point[0], point[1]};
  }
  if (!k0_start && !(spec.analysis == GeneralAnalysis::collapse && spec.settle_duration > 0.0) &&
      spec.analysis != GeneralAnalysis::strength_reduction) {
    initial.fail("type",
                 "gravity loading from zero needs a damped stage: expected [analysis] "
                 "settle_duration > 0, found 0");
  }
  if (spec.analysis == GeneralAnalysis::strength_reduction) {
    for (std::size_t k = 0; k < spec.materials.size(); ++k) {
      const std::string model(spec.materials[k].model->name());
      if (model != "mohr-coulomb" && model != "linear-elastic") {
        sections[k].fail("material",
                         "strength reduction divides the strength of perfectly plastic "
                         "Mohr-Coulomb (a linear-elastic region is kept as it is): expected "
                         "\"mohr-coulomb\" or \"linear-elastic\", found \"" +
                             model + "\"");
      }
    }
  }
  spec.snapshots = read_snapshots(config);
  spec.run = RunSettings::read(config);
  spec.description = describe(spec);
  config.reject_unknown();
  return spec;
}
}  // namespace

nlohmann::json run_general_scene(Config& config, const RunOptions& options) {
  const GeneralSpec spec = read_spec(config);
  return run_general(spec, options);
}

}  // namespace shearband::sph
