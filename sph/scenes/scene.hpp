// The interface every SPH scene implements, and what the run loop (sph/run_loop.hpp) gives back.
// A scene reads its configuration in its constructor (InputError on bad input, before any work),
// builds the particles and walls of each loading case, moves its boundaries in time, names and
// measures its history columns, and writes its summary keys and figures. Everything else — time
// stepping, history rows, frames, progress, checkpoints and --resume, watchdogs, the outputs of a
// failed or interrupted run — is the run loop's, the same for every scene.
#pragma once

#include <iosfwd>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "config/config.hpp"
#include "sph/engine.hpp"
#include "sph/vtp_writer.hpp"

namespace shearband::sph {

// The [output] and [run] keys every scene shares.
struct RunSettings {
  int frames = 10;                  // VTK frames per case
  bool plots = true;                // PNG figures
  long checkpoint_every = 0;        // steps between checkpoints (0: a tenth of each case)
  double checkpoint_minutes = 0.0;  // also every this many minutes of wall time (0: off)
  // Refused before anything is built: sized for a machine of a few GB (about 2 KB per particle
  // in 2D and 5 KB in 3D with the neighbour lists).
  long max_particles = 1000000;
  int threads = 0;  // OpenMP threads of the engine (0: OMP_NUM_THREADS or every core)
  // Watchdogs (sph/watchdogs.hpp); 0 switches one off.
  double kinetic_energy_growth = 10.0;  // factor per window of the kinetic energy watch
  double time_step_fraction = 0.5;      // of the engine's step, for the time-step watchdog
  // Per-particle arrays of the frames (sph/frame_writer.hpp), in the order given.
  std::vector<std::string> fields;
  // Per-particle det Q and second-order work with their global indicators
  // (scenes/localised_scene.hpp).
  bool localisation = false;
  static RunSettings read(Config& config);
};

struct CaseRecord {
  long steps = 0;
  double time_step = 0.0;
  double time = 0.0;  // simulated time of the case (s)
  std::size_t particles = 0, wall_particles = 0;
};

struct LoopResult {
  // Every recorded row, cases in order: case, time, then the scene's columns.
  std::vector<std::vector<double>> rows;
  std::vector<CaseRecord> cases;
  double wall_time = 0.0, cpu_time = 0.0;  // of this session
  long session_steps = 0;                  // steps run in this session
  double session_particle_steps = 0.0;     // soil particle-steps of this session
  double session_all_particle_steps = 0.0;
  bool resumed = false;
  long resumed_at_step = 0;  // global step count of the checkpoint resumed from
  // "finished", "failed" (a watchdog or a numerical failure) or "interrupted" (a signal or
  // RunOptions::stop_after_steps).
  std::string status = "finished";
  std::string reason;
  long step = 0;         // steps of the case reached
  double time = 0.0;     // simulated time reached in that case
  int case_index = 0;    // the case reached
  std::string watchdog;  // the watchdog that stopped a failed run (watchdogs.hpp), if one did
  long neighbour_rebuilds = 0;
  long particle_reorders = 0;  // Engine::reorders, summed over the cases
};

template <int D>
class Scene {
 public:
  virtual ~Scene() = default;
  virtual std::string name() const = 0;
  // What a checkpoint must match to be resumed (scene, model, resolution, loading).
  virtual std::string fingerprint() const = 0;
  virtual const Model& model() const = 0;
  virtual const RunSettings& run_settings() const = 0;
  virtual int cases() const { return 1; }
  // Whether history.csv starts with the case column (scenes with several loading cases).
  virtual bool numbered_cases() const { return false; }
  // The soil and wall particles the scene will build (checked against [run] max_particles
  // before anything is built).
  virtual std::size_t estimated_particles() const = 0;
  // The engine of case k at t = 0.
  virtual std::unique_ptr<Engine<D>> build(int k) = 0;
  virtual double duration(int k) const = 0;
  // Called before every step: prescribed boundary motion at the engine's time.
  virtual void move_boundaries(int, Engine<D>&) {}
  // History columns after "case" and "time", and one row of them.
  virtual std::vector<std::string> columns() const = 0;
  virtual void measure(int k, const Engine<D>& engine, double* row) = 0;
  // Called after every step (events such as a measurement at a given strain).
  virtual void after_step(int, const Engine<D>&) {}
  // Whether case k is over before its duration (a collapse at rest), asked after after_step.
  virtual bool case_complete(int) const { return false; }
  // Called at the end of case k (or at the last good step of a failed run) with its engine.
  virtual void finish_case(int, const Engine<D>&) {}
  // The scene's summary keys from the rows (it may fill reference columns of the rows).
  virtual nlohmann::json summary(LoopResult& result) = 0;
  // Point arrays the VTK frames carry besides the loop's own (one value per soil particle).
  virtual std::vector<vtp::Array> frame_fields(const Engine<D>&) { return {}; }
  // The scene's own data files (history.csv is the loop's), written whether or not figures are.
  virtual void write_data(const LoopResult&, const std::string&) {}
  // Figures ([output] plots); returns their names.
  virtual nlohmann::json write_outputs(const LoopResult&, const std::string&) {
    return nlohmann::json::array();
  }
  // The scene's running state (checkpoints).
  virtual void save(std::ostream&) const {}
  virtual void restore(std::istream&) {}
};

}  // namespace shearband::sph
