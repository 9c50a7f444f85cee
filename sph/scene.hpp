// SPH scenes of thesis chapter 4 read from a scene file: the confined disc (§4.3.3), the
// plane-strain biaxial test (§4.4.1) and the triaxial cylinder (§4.4.2). A scene builds the
// particles and walls, runs the engine and writes summary.json, history.csv, the VTK frames and
// the figures into a folder.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "config/config.hpp"

namespace shearband::sph {

struct RunOptions {
  std::string directory = "sph-output";
  bool progress = true;  // a progress line on stderr
};

// Reads every key (InputError on bad input), runs, writes the outputs; returns the summary.
nlohmann::json run_scene(Config& config, const RunOptions& options);

// Closed-form plane-strain and triaxial Mohr-Coulomb strength q = sigma_1 - sigma_3 at a lateral
// stress sigma_3 (compression positive), from sigma_1 = sigma_3 N + 2 c sqrt(N),
// N = (1 + sin phi) / (1 - sin phi). Angles in radians.
double mohr_coulomb_deviatoric_strength(double lateral_stress, double cohesion,
                                        double friction_angle);

// Inclination (degrees from the x axis, folded into [0, 90]) of the dominant shear band among
// particles at (x, y) with deviatoric strain `strain`, by a Hough transform on the most strained
// 20 % (see scene.cpp); `spacing` is the particle spacing. 0 when nothing is localised.
double shear_band_angle(const std::vector<double>& x, const std::vector<double>& y,
                        const std::vector<double>& strain, double spacing);

}  // namespace shearband::sph
