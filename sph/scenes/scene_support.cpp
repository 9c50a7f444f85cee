#include "sph/scenes/scene_support.hpp"

#include <cmath>
#include <sstream>

#include "core/errors.hpp"
#include "models/model_factory.hpp"
#include "sph/output.hpp"
#include "sph/scene.hpp"

namespace shearband::sph {

SceneHead read_scene_head(Config& config, const std::string& type, int required_dimension,
                          int default_dimension) {
  SceneHead head;
  ConfigSection scene = config.section("scene");
  scene.choice("type", {type.c_str()});
  const int low = required_dimension > 0 ? required_dimension : 2;
  const int high = required_dimension > 0 ? required_dimension : 3;
  head.dimension = static_cast<int>(scene.integer_or("dimension", default_dimension, low, high));
  if (!config.has_section("material")) {
    throw InputError(config.source_name() + ": missing [material] section (the soil model)");
  }
  ConfigSection material = config.section("material");
  ConfigSection integration = config.section_or_empty("integration");
  head.model = make_model(material, integration);
  const double density = material.number("density", Range::positive());
  ConfigSection sph = config.section("sph");
  head.physics = read_sph_physics(sph, density, head.dimension);
  return head;
}

geometry::SlopeGeometry read_slope_geometry(Config& config, const PhysicsSettings& physics) {
  ConfigSection geometry = config.section("geometry");
  geometry::SlopeGeometry g;
  g.slope_height = geometry.number("slope_height", Range::positive());
  g.slope_angle = geometry.number("slope_angle", Range{0.0, 90.0, false, true});
  g.crest_length = geometry.number("crest_length", Range::positive());
  g.toe_length = geometry.number_or("toe_length", 0.0, Range::non_negative());
  g.foundation_depth = geometry.number_or("foundation_depth", 0.0, Range::non_negative());
  geometry::validate(g, config.source_name() + ": [geometry]");
  require_kernel_room(geometry, "slope_height", g.slope_height, physics);
  return g;
}

void require_kernel_room(ConfigSection& section, const char* key, double length,
                         const PhysicsSettings& physics) {
  const double support = 2.0 * physics.smoothing_ratio * physics.spacing;
  if (length < 2.0 * support) {
    std::ostringstream message;
    message << "expected at least two kernel supports (" << 2.0 * support << " m for spacing "
            << physics.spacing << " and smoothing ratio " << physics.smoothing_ratio << "), found "
            << length;
    section.fail(key, message.str());
  }
}

void refuse_gravity(Config& config, const PhysicsSettings& physics, const std::string& scene) {
  if (!physics.gravity.enabled) return;
  ConfigSection sph = config.section("sph");
  sph.fail("gravity",
           "the " + scene + " scene does not compose gravity: expected false, found true");
}

double deviatoric_strain(const Vector6& strain) {
  const Vector6 e = deviator(strain);
  return std::sqrt(0.5 * e.dot(e));
}

nlohmann::json write_case_figure(const CaseFigure& figure, int cases,
                                 const std::string& directory) {
  const std::string dir = directory + "/";
  nlohmann::json figures = nlohmann::json::array();
  std::ostringstream script;
  script << "set datafile separator ','\nset grid\nset key below\n"
         << "set xlabel '" << figure.x_label << "'\nset ylabel '" << figure.y_label << "'\n"
         << "set title '" << figure.title << "'\nplot ";
  const std::string file = "'" + dir + "history.csv'";
  for (int k = 0; k < cases; ++k) {
    const std::string select = "($1==" + std::to_string(k) + "?";
    script << (k ? ", " : "") << file << " using " << select << "$3*100:1/0):($"
           << figure.measured_column << "/1e3) with points pt 7 ps 0.5 lc " << k + 1 << " title '"
           << figure.case_labels[k] << "'";
    if (figure.reference_column > 0) {
      script << ", " << file << " using " << select << "$3*100:1/0):($" << figure.reference_column
             << "/1e3) with lines lw 1.5 dt 2 lc rgb 'black' "
             << (k ? "notitle" : "title '" + figure.reference_title + "'");
    }
  }
  if (run_gnuplot(script.str(), dir + figure.file)) figures.push_back(figure.file);
  return figures;
}

}  // namespace shearband::sph
