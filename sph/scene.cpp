// `shearband sph` (DESIGN.md §4): the [sph] keys of every scene, the scene's runner by name
// (scenes/registry.hpp), and the closed-form strength the specimen scenes compare with.
#include "sph/scene.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/constants.hpp"
#include "sph/engine.hpp"
#include "sph/scenes/registry.hpp"

namespace shearband::sph {

PhysicsSettings read_sph_physics(ConfigSection& sph, double density, int dimension) {
  PhysicsSettings physics;
  physics.density = density;
  physics.spacing = sph.number("spacing", Range::positive());
  const std::string kernel =
      sph.choice_or("kernel", "cubic-spline", {"cubic-spline", "wendland-c2"});
  physics.kernel = kernel == "cubic-spline" ? KernelType::cubic_spline : KernelType::wendland_c2;
  physics.smoothing_ratio = sph.number_or("smoothing_ratio", physics.smoothing_ratio,
                                          stable_smoothing_range(physics.kernel));
  physics.courant = sph.number_or("courant", physics.courant, Range{0.0, 1.0, true, false});
  physics.integrator = sph.choice_or("integrator", "leap-frog", {"leap-frog", "rk4"}) == "rk4"
                           ? Integrator::rk4
                           : Integrator::leap_frog;
  physics.stress_divergence = terms::StressDivergenceParameters::read(sph);
  physics.kernel_correction = terms::KernelCorrectionParameters::read(sph);
  physics.artificial_viscosity = terms::ArtificialViscosityParameters::read(sph);
  physics.artificial_stress = terms::ArtificialStressParameters::read(sph);
  physics.damping = terms::ViscousDampingParameters::read(sph);
  physics.confinement = terms::ConfiningBoundaryParameters::read(sph, dimension);
  physics.gravity = terms::GravityParameters::read(sph);
  physics.walls = terms::WallParameters::read(sph);
  return physics;
}

long read_reorder_every(ConfigSection& sph) {
  return sph.integer_or("reorder_every", kGeneralReorderEvery, 0, 1L << 30);
}

double mohr_coulomb_deviatoric_strength(double lateral_stress, double cohesion,
                                        double friction_angle) {
  const double s = std::sin(friction_angle);
  return (2.0 * lateral_stress * s + 2.0 * cohesion * std::cos(friction_angle)) / (1.0 - s);
}

nlohmann::json run_scene(Config& config, const RunOptions& options) {
  ConfigSection scene = config.section("scene");
  const std::string type = scene.text_or("type", "");
  const SceneRunner run = find_scene(type);
  if (run == nullptr) {
    std::string names;
    for (const SceneEntry& entry : registered_scenes()) {
      names += (names.empty() ? "" : ", ") + std::string(entry.name);
    }
    scene.fail("type", "expected one of " + names + ", found '" + type + "'");
  }
  return run(config, options);
}

}  // namespace shearband::sph
