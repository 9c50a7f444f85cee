// The homogeneous element scenes of thesis chapter 3: `simple-shear` (§3.5.3-3.5.4, Mohr-Coulomb
// perfect and softening, boundary area with the prescribed velocity of Eq 3.78) and
// `element-test` (§3.5.2, Perzyna plane-strain compression at several loading rates), and the
// run loop they share: one engine per loading case (normal stress or loading rate), history rows
// kept in memory, checkpoints for `shearband sph --resume`, reference solutions filled in after
// the run from the recorded rows (verification/pointwise/homogeneous_solutions.hpp).
#pragma once

#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "config/config.hpp"
#include "sph/engine.hpp"
#include "sph/scene.hpp"

namespace shearband::sph {

nlohmann::json run_simple_shear(Config& config, const RunOptions& options);
nlohmann::json run_element_test(Config& config, const RunOptions& options);

// The head every element scene file shares: [scene] type (must be `type`) and dimension 2, the
// [material] model and density, and the [sph] keys.
PhysicsSettings read_element_head(Config& config, const char* type, std::unique_ptr<Model>& model);

// The [output] keys of the element scenes.
struct ElementOutput {
  int frames = 10;
  bool plots = true;
  long checkpoint_every = 0;
};
ElementOutput read_element_output(Config& config);

// Fails `key` of `section` unless `length` holds two kernel supports.
void require_kernel_room(ConfigSection& section, const char* key, double length,
                         const PhysicsSettings& physics);

struct CaseLoop {
  std::string scene;        // scene type, for messages and the summary
  std::string fingerprint;  // what a checkpoint must match to be resumed
  int cases = 1;
  // History columns; the loop writes the first two ("case", "time") and `measure` the rest.
  std::vector<std::string> columns;
  std::function<std::unique_ptr<Engine<2>>(int)> build;         // the engine of case k at t = 0
  std::function<double(int)> duration;                          // simulated time of case k (s)
  std::function<void(int, const Engine<2>&, double*)> measure;  // columns 2.. of a row
  int frames = 0;                                               // VTK frames per case
  long checkpoint_every = 0;  // steps between checkpoints (0: a tenth of each case)
};

struct CaseRecord {
  long steps = 0;
  double time_step = 0.0;
  std::size_t particles = 0, wall_particles = 0;
};

struct LoopResult {
  std::vector<std::vector<double>> rows;  // every recorded row, cases in order
  std::vector<CaseRecord> cases;
  double wall_time = 0.0, cpu_time = 0.0;  // of this session
  bool resumed = false;
  bool interrupted = false;  // stopped by RunOptions::stop_after_steps
  long resumed_at_step = 0;  // global step count of the checkpoint resumed from
};

// Runs every case (from the checkpoint in options.resume when given), writing frames and
// checkpoints into options.directory; history.csv and summary.json are the caller's.
LoopResult run_cases(const CaseLoop& loop, const RunOptions& options);

// history.csv text of rows with the given columns.
std::string history_text(const std::vector<std::string>& columns,
                         const std::vector<std::vector<double>>& rows);

// The figure of an element scene: one curve per loading case (column `measured_column` of
// history.csv, 1-based, against the strain in column 3) with its reference as a dashed line
// when `reference_column` is non-zero.
struct CaseFigure {
  std::string file, title, x_label, y_label, reference_title;
  std::vector<std::string> case_labels;
  int measured_column = 0, reference_column = 0;
};
// Writes history.csv and, when `plots`, the figure into `directory`; returns the figures
// written (for summary.json).
nlohmann::json write_case_outputs(const CaseLoop& loop, const LoopResult& result,
                                  const CaseFigure& figure, bool plots,
                                  const std::string& directory);

// The summary keys every scene has (scene, particles, steps, wall time, throughput).
nlohmann::json common_summary(const CaseLoop& loop, const LoopResult& result, const Model& model);

}  // namespace shearband::sph
