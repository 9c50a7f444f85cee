// What the scene files share: the head of a scene file (scene type and dimension, the material
// model, the [sph] keys), the kernel-room check of a length, and the figure of a scene with
// several loading cases.
#pragma once

#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "config/config.hpp"
#include "sph/engine.hpp"
#include "sph/geometry/presets.hpp"
#include "sph/scenes/scene.hpp"

namespace shearband::sph {

// [scene] type (must be `type`) and dimension (`dimension` when > 0, else 2 or 3 from the
// file with `default_dimension`), the [material] model and density, the [sph] keys.
struct SceneHead {
  int dimension = 2;
  PhysicsSettings physics;
  std::unique_ptr<Model> model;
};
SceneHead read_scene_head(Config& config, const std::string& type, int required_dimension,
                          int default_dimension);

// Fails `key` of `section` unless `length` holds two kernel supports.
void require_kernel_room(ConfigSection& section, const char* key, double length,
                         const PhysicsSettings& physics);

// The [geometry] keys of a slope (slope_height, slope_angle, crest_length, toe_length,
// foundation_depth), validated, the height with room for the kernel: the slope and
// rainfall-slope scenes.
geometry::SlopeGeometry read_slope_geometry(Config& config, const PhysicsSettings& physics);

// Fails [sph] gravity when the scene does not compose the gravity term.
void refuse_gravity(Config& config, const PhysicsSettings& physics, const std::string& scene);

// Thesis §4.4.1: eps_dev = (e:e / 2)^(1/2) with e the deviatoric strain tensor.
double deviatoric_strain(const Vector6& strain);

// The figure of a scene with several loading cases: one curve per case (column
// `measured_column` of history.csv, 1-based, against the strain in column 3) with its
// reference as a dashed line when `reference_column` is non-zero.
struct CaseFigure {
  std::string file, title, x_label, y_label, reference_title;
  std::vector<std::string> case_labels;
  int measured_column = 0, reference_column = 0;
};
nlohmann::json write_case_figure(const CaseFigure& figure, int cases, const std::string& directory);

}  // namespace shearband::sph
