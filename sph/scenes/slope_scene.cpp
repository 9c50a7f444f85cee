// The `slope` scene (issue 17), a preset of the general scene (general_scene.hpp): the slope of
// sph/geometry/presets.hpp (crest, face, toe, foundation; base fixed, rollers on the sides) from
// its [geometry] keys, one perfectly plastic Mohr-Coulomb region at its K0 start, run by
// run_general: collapse (damped `settle_duration`, then the free `duration`) or
// strength-reduction (docs/slopes.md).
#include <iomanip>
#include <sstream>

#include "sph/analysis/geostatic_stress.hpp"
#include "sph/geometry/presets.hpp"
#include "sph/scenes/general_scene.hpp"
#include "sph/scenes/scene_support.hpp"

namespace shearband::sph {

namespace {

void require_perfect_mohr_coulomb(const Model& model, ConfigSection& material) {
  if (model.mohr_coulomb_parameters() == nullptr || std::string(model.name()) != "mohr-coulomb") {
    material.fail("model",
                  "the slope scene divides the strength of perfectly plastic "
                  "Mohr-Coulomb: expected \"mohr-coulomb\", found \"" +
                      std::string(model.name()) + "\"");
  }
}

std::string describe(const geometry::SlopeGeometry& g) {
  std::ostringstream text;
  text << std::setprecision(17) << "H=" << g.slope_height << " angle=" << g.slope_angle
       << " crest=" << g.crest_length << " toe=" << g.toe_length << " D=" << g.foundation_depth;
  return text.str();
}

GeneralSpec read_spec(Config& config) {
  GeneralSpec spec;
  spec.scene = "slope";
  SceneHead head = read_scene_head(config, "slope", 2, 2);
  spec.physics = head.physics;
  ConfigSection material = config.section("material");
  require_perfect_mohr_coulomb(*head.model, material);
  if (!spec.physics.gravity.enabled) {
    config.section("sph").fail("gravity", "a slope needs gravity: expected true, found false");
  }
  spec.physics.damping.enabled = false;
  {
    ConfigSection sph = config.section("sph");
    spec.physics.reorder_every = read_reorder_every(sph);
  }
  const geometry::SlopeGeometry g = read_slope_geometry(config, spec.physics);
  spec.description = describe(g);
  ConfigSection loading = config.section_or_empty("loading");
  spec.domain.regions.push_back(geometry::slope_polygon(g));
  spec.domain.walls = geometry::slope_walls(g);
  spec.domain.initial_stress = scenes::InitialStress::k0;
  spec.domain.earth_pressure_coefficient = loading.number_or(
      "earth_pressure_coefficient",
      analysis::elastic_earth_pressure_coefficient(head.model->elastic().poisson()),
      Range::non_negative());
  spec.materials.push_back({"material", std::move(head.model), spec.physics.density});
  // The crest edge, the top of the face.
  spec.control_point = {g.face_top_x(), g.foundation_depth + g.slope_height};
  read_general_analysis(config, spec, g.slope_height);
  spec.snapshots = read_snapshots(config);
  spec.run = RunSettings::read(config);
  config.reject_unknown();
  return spec;
}
}  // namespace

nlohmann::json run_slope_scene(Config& config, const RunOptions& options) {
  const GeneralSpec spec = read_spec(config);
  return run_general(spec, options);
}

}  // namespace shearband::sph
