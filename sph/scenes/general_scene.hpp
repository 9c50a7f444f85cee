// The general 2D soil problem under gravity (issue 17), of which the `slope` scene is a preset:
// soil regions (polygons, or particles from a CSV file) each with its own material, rigid walls
// as polylines (no-slip, free-slip or frictional; a gate taken away at t = 0), a K0 start or
// gravity loading from zero, and one of two analyses:
// - collapse: a damped stage (`settle_duration`, thesis Eqs 3.16-3.18 with the velocity form of
//   Eq 4.9) that brings the start to equilibrium under gravity, gates in place, then the free
//   run of `duration` without damping or gates: run-out (towards +x or -x, whichever way the
//   deposit spreads), final profile, largest displacement, failure surface, the energy budget of
//   the free run, snapshots of the deviatoric strain and displacement;
// - strength-reduction: trials of every region's c and tan(phi) divided by F
//   (analysis/strength_reduction.hpp), each a damped run judged by the FailureMonitor of
//   analysis/failure_criterion.hpp; the factor of safety is bracketed and bisected
//   (docs/slopes.md). Each trial runs through the run loop in its own folder (trial_NN).
#pragma once

#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "config/config.hpp"
#include "sph/analysis/failure_criterion.hpp"
#include "sph/analysis/rest_criterion.hpp"
#include "sph/analysis/strength_reduction.hpp"
#include "sph/scene.hpp"
#include "sph/scenes/scene.hpp"
#include "sph/scenes/soil_domain.hpp"

namespace shearband::sph {

enum class GeneralAnalysis { collapse, strength_reduction };

struct GeneralMaterial {
  std::string name;  // the region's name, or the [materials] table it names
  std::shared_ptr<const Model> model;
  double density = 0.0;
};

// The history.csv columns the general scene can write, by name.
const std::vector<std::string>& general_history_columns();

// A band of published front positions drawn on the profile figure (the column's channel laws).
struct FrontReference {
  double low = 0.0, high = 0.0;  // x of the front (m); low = high: none
  std::string label;
};

struct GeneralSpec {
  std::string scene = "general";  // the scene name the run reports ("slope" for the preset)
  std::string description;        // what the fingerprint adds (the preset's geometry keys)
  PhysicsSettings physics;        // damping off: the stages switch it on
  RunSettings run;
  // Regions (Polygon::region = material index) or points, walls, the initial stress and the
  // densities/K0 of each material (empty for one material of physics.density).
  scenes::SoilDomain domain;
  std::vector<GeneralMaterial> materials;
  GeneralAnalysis analysis = GeneralAnalysis::collapse;
  double settle_duration = 1.0, duration = 5.0;  // collapse stages (s); no damped stage at 0
  double trial_duration = 2.0;                   // strength-reduction trial (s)
  analysis::StrengthReductionSettings search;
  // The collapse's free run ends once the soil is at rest (analysis/rest_criterion.hpp).
  analysis::RestSettings rest;
  analysis::FailureCriterionSettings criterion;
  double band_fraction = 0.5;  // band: deviatoric strain >= this fraction of the largest
  // The soil particle nearest this point at t = 0 is the control point of the criterion.
  geometry::Point control_point = geometry::Point::Zero();
  // Times (s, of the free run in a collapse, of each trial otherwise) of the snapshots.
  std::vector<double> snapshots;
  // history.csv columns, a selection of general_history_columns() in the order given (a preset
  // keeps the columns it always wrote); strength reduction needs kinetic_energy and
  // control_displacement, the energy keys of the summary the three energies.
  std::vector<std::string> history = general_history_columns();
  // Keys a preset adds to summary.json as they are (its geometry), and the length `runout` is
  // divided by for `runout_ratio` (Delta L / L0 of a column; 0: not reported).
  nlohmann::json preset_keys = nlohmann::json::object();
  double runout_reference = 0.0;
  FrontReference front_reference;
  // The height above the floor at which the deposit's front is also read (`front_at_thickness`).
  double runout_thickness = 0.0;
};

// The [analysis] keys the general scene and its presets share (spec.physics read before);
// `height` is the scale of the default runaway displacement (a tenth of it).
void read_general_analysis(Config& config, GeneralSpec& spec, double height);
// The [analysis] keys of the at-rest stop of a collapse (docs/slopes.md, "Stopping at rest");
// `height` is the soil's, whose free-fall time sqrt(height / g) is the default window.
analysis::RestSettings read_rest_settings(Config& config, const PhysicsSettings& physics,
                                          double height);
// [analysis] runout_thickness (m, positive): by default a fifth of `height`, the soil's, where the
// run-out study read a deposit's body (docs/slopes.md).
double read_runout_thickness(Config& config, double height);
// [output] snapshots: increasing non-negative times.
std::vector<double> read_snapshots(Config& config);

// Runs a general description (after every key was read: no input errors past this point).
nlohmann::json run_general(const GeneralSpec& spec, const RunOptions& options);

}  // namespace shearband::sph
