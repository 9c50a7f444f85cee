// The `column-collapse` scene (issue 17), a preset of the general scene (general_scene.hpp): the
// column [0, width] x [0, height] of sph/geometry/presets.hpp in a tank (floor no-slip, free-slip
// or frictional; free-slip back and end walls), one material at its K0 stress behind a gate at
// x = width that is gone at t = 0, slumping under gravity without damping, run by run_general.
// Its [geometry], [floor] and [loading] keys build the general description; summary.json keeps
// the column's keys (runout, runout_ratio = Delta L / L0, final_height, height_at_wall, the
// front where the surface comes down through [analysis] runout_thickness, by default H0/5, the
// energy budget), history.csv the column's columns, free_surface_profile.csv the final surface.
#include <cmath>
#include <iomanip>
#include <sstream>

#include "models/mohr_coulomb.hpp"
#include "sph/analysis/geostatic_stress.hpp"
#include "sph/geometry/presets.hpp"
#include "sph/scenes/general_scene.hpp"
#include "sph/scenes/scene_support.hpp"

namespace shearband::sph {

namespace {
using geometry::WallMode;

struct Floor {
  WallMode mode = WallMode::frictional;
  double friction = 0.0;
};

Floor read_floor(Config& config, const Model& model) {
  ConfigSection section = config.section_or_empty("floor");
  const std::string type =
      section.choice_or("type", "frictional", {"frictional", "free-slip", "no-slip"});
  Floor floor;
  floor.mode = type == "frictional"  ? WallMode::frictional
               : type == "free-slip" ? WallMode::free_slip
                                     : WallMode::no_slip;
  if (floor.mode != WallMode::frictional) return floor;
  // The floor of Bui et al. (2008) is as rough as the rods: mu = tan(phi) unless given.
  const MohrCoulombParameters* mohr_coulomb = model.mohr_coulomb_parameters();
  floor.friction = mohr_coulomb != nullptr && !section.has("friction_coefficient")
                       ? std::tan(mohr_coulomb->friction_peak)
                       : section.number("friction_coefficient", Range::non_negative());
  return floor;
}

geometry::ColumnGeometry read_geometry(Config& config, const PhysicsSettings& physics) {
  ConfigSection section = config.section("geometry");
  geometry::ColumnGeometry g;
  g.width = section.number("width", Range::positive());
  g.height = section.number("height", Range::positive());
  g.tank_length = section.number_or("tank_length", 3.0 * g.width, Range::positive());
  g.tank_height = section.number_or("tank_height", 1.5 * g.height, Range::positive());
  if (g.tank_length <= g.width) {
    std::ostringstream message;
    message << "expected a tank longer than the column width " << g.width << " m, found "
            << g.tank_length;
    section.fail("tank_length", message.str());
  }
  require_kernel_room(section, "height", g.height, physics);
  require_kernel_room(section, "width", g.width, physics);
  return g;
}

std::string describe(const geometry::ColumnGeometry& g, const Floor& floor) {
  std::ostringstream text;
  text << std::setprecision(17) << "width=" << g.width << " height=" << g.height
       << " tank=" << g.tank_length << 'x' << g.tank_height
       << " floor=" << static_cast<int>(floor.mode) << ':' << floor.friction;
  return text.str();
}

// The channel-experiment run-out laws of docs/slopes.md: Delta L / L0 = 1.2 a (Lube et al.
// 2005, a < 1.8) to 1.8 a (Lajeunesse et al. 2005); a plane-strain run may go further.
FrontReference channel_laws(const geometry::ColumnGeometry& g) {
  const double a = g.aspect_ratio();
  if (a >= 1.8) return {};
  return {g.width * (1.0 + 1.2 * a), g.width * (1.0 + 1.8 * a), "front, channel laws"};
}

GeneralSpec read_spec(Config& config) {
  GeneralSpec spec;
  spec.scene = "column-collapse";
  SceneHead head = read_scene_head(config, "column-collapse", 2, 2);
  spec.physics = head.physics;
  ConfigSection sph = config.section("sph");
  spec.physics.reorder_every = read_reorder_every(sph);
  if (!spec.physics.gravity.enabled) {
    sph.fail("gravity", "a collapse needs gravity: expected true, found false");
  }
  if (spec.physics.damping.enabled) {
    sph.fail("damping",
             "the collapse runs undamped (a damped stage before the release is [loading] "
             "settle_duration): expected false, found true");
  }
  const geometry::ColumnGeometry g = read_geometry(config, spec.physics);
  const Floor floor = read_floor(config, *head.model);

  ConfigSection loading = config.section_or_empty("loading");
  spec.analysis = GeneralAnalysis::collapse;
  spec.duration = loading.number_or("duration", 1.0, Range::positive());
  spec.settle_duration = loading.number_or("settle_duration", 0.0, Range::non_negative());
  // The laterally confined elastic column behind the gate (docs/slopes.md).
  const double k0 = loading.number_or(
      "earth_pressure_coefficient",
      analysis::elastic_earth_pressure_coefficient(head.model->elastic().poisson()),
      Range::non_negative());

  spec.domain.regions.push_back(geometry::column_polygon(g));
  spec.domain.walls = geometry::column_walls(g, floor.mode, WallMode::free_slip, floor.friction);
  spec.domain.initial_stress = scenes::InitialStress::k0;
  spec.domain.earth_pressure_coefficient = k0;
  spec.materials.push_back({"material", std::move(head.model), spec.physics.density});
  spec.control_point = {g.width, g.height};  // the top corner at the gate
  spec.description = describe(g, floor);
  spec.history = {"kinetic_energy", "potential_energy", "internal_work", "front", "height"};
  spec.preset_keys = {{"width", g.width},
                      {"height", g.height},
                      {"aspect_ratio", g.aspect_ratio()},
                      {"earth_pressure_coefficient", k0},
                      {"floor_friction", floor.friction}};
  spec.runout_reference = g.width;
  spec.front_reference = channel_laws(g);
  spec.rest = read_rest_settings(config, spec.physics, g.height);
  spec.runout_thickness = read_runout_thickness(config, g.height);
  spec.snapshots = read_snapshots(config);
  spec.run = RunSettings::read(config);
  config.reject_unknown();
  return spec;
}
}  // namespace

nlohmann::json run_column_collapse_scene(Config& config, const RunOptions& options) {
  const GeneralSpec spec = read_spec(config);
  return run_general(spec, options);
}

}  // namespace shearband::sph
