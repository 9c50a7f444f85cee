// `shearband sph`: runs the scene a scene file names (sph/scenes/scene_list.def: the confined disc
// (§4.3.3), the plane-strain biaxial test (§4.4.1) and the triaxial cylinder (§4.4.2) of thesis
// chapter 4, simple shear (§3.5.3-3.5.4) and the Perzyna element test (§3.5.2) of chapter 3)
// through the run loop (sph/run_loop.hpp), which writes summary.json, history.csv, the VTK frames
// and the figures into a folder.
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "config/config.hpp"

namespace shearband::sph {

template <int D>
class Engine;
struct PhysicsSettings;

// The [sph] keys every scene shares (spacing, kernel, smoothing ratio, Courant number and one key
// per optional term), with their ranges; `density` is [material] density.
PhysicsSettings read_sph_physics(ConfigSection& sph, double density, int dimension);
// `[sph] reorder_every` of the scenes that keep nothing by particle index outside the engine
// (general, slope, column-collapse): PhysicsSettings::reorder_every, default
// kGeneralReorderEvery (docs/sph.md, "Particle order, session 12").
inline constexpr long kGeneralReorderEvery = 10;
long read_reorder_every(ConfigSection& sph);

struct RunOptions {
  std::string directory = "sph-output";
  bool progress = true;  // a progress line on stderr
  // A folder holding checkpoint.bin from an earlier run of the same scene: continue from it.
  std::string resume;
  // For tests of the restart: stop after this many steps of this session, with
  // a checkpoint, as an interrupted run would (0: run to the end); and a look at the engine at
  // the end of every loading case.
  long stop_after_steps = 0;
  std::function<void(int, const Engine<2>&)> on_case_end;
  // A look at the engine of every loading case once it is built (benchmarks: its particles).
  std::function<void(int, const Engine<2>&)> on_case_start;
  // Called after every step with the step of the case (tests: raise a signal at a known step).
  std::function<void(long)> on_step;
};

// Reads every key (InputError on bad input), runs, writes the outputs; returns the summary.
nlohmann::json run_scene(Config& config, const RunOptions& options);

// Closed-form plane-strain and triaxial Mohr-Coulomb strength q = sigma_1 - sigma_3 at a lateral
// stress sigma_3 (compression positive), from sigma_1 = sigma_3 N + 2 c sqrt(N),
// N = (1 + sin phi) / (1 - sin phi). Angles in radians.
double mohr_coulomb_deviatoric_strength(double lateral_stress, double cohesion,
                                        double friction_angle);

}  // namespace shearband::sph
