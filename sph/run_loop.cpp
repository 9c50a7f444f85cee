// The run loop (run_loop.hpp). A checkpoint (DIR/checkpoint.bin, written atomically) holds the
// scene's fingerprint, the case and rows so far, the frame list, the scene's running state and
// the engine's state (Engine::save); --resume DIR rebuilds the case's engine from the scene file,
// restores it and continues, so the particles evolve bit for bit as in an uninterrupted run.
#include "sph/run_loop.hpp"

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "core/errors.hpp"
#include "core/interrupt.hpp"
#include "io/progress.hpp"
#include "sph/binary_io.hpp"
#include "sph/frame_writer.hpp"
#include "sph/output.hpp"
#include "sph/parallel.hpp"
#include "sph/scenes/localised_scene.hpp"
#include "sph/scenes/scene_support.hpp"
#include "sph/vtp_writer.hpp"

namespace shearband::sph {

RunSettings RunSettings::read(Config& config) {
  RunSettings settings;
  ConfigSection output = config.section_or_empty("output");
  settings.frames = static_cast<int>(output.integer_or("frames", settings.frames, 0, 100000));
  settings.plots = output.boolean_or("plots", settings.plots);
  settings.localisation = output.boolean_or("localisation", settings.localisation);
  settings.checkpoint_every =
      output.integer_or("checkpoint_every", settings.checkpoint_every, 0, 1L << 40);
  settings.checkpoint_minutes =
      output.number_or("checkpoint_minutes", settings.checkpoint_minutes, Range::non_negative());
  ConfigSection run = config.section_or_empty("run");
  settings.max_particles = run.integer_or("max_particles", settings.max_particles, 1, 1L << 40);
  settings.threads = static_cast<int>(run.integer_or("threads", settings.threads, 0, 4096));
  settings.kinetic_energy_growth =
      run.number_or("kinetic_energy_growth", settings.kinetic_energy_growth, Range::non_negative());
  if (settings.kinetic_energy_growth > 0.0 && settings.kinetic_energy_growth <= 1.0) {
    run.fail("kinetic_energy_growth", "expected 0 (off) or a factor above 1, found " +
                                          std::to_string(settings.kinetic_energy_growth));
  }
  settings.time_step_fraction = run.number_or("time_step_fraction", settings.time_step_fraction,
                                              Range{0.0, 1.0, false, true});
  settings.fields = read_frame_fields(output);
  return settings;
}

namespace {
constexpr unsigned long long kLoopMagic = 0x53484244434b5054ULL;  // "SHBDCKPT"
constexpr int kLoopVersion = 3;

// The path of the first number in `value` that is NaN or infinite ("" when none).
std::string first_non_finite(const nlohmann::json& value, const std::string& path = "") {
  if (value.is_number_float() && !std::isfinite(value.get<double>())) return path;
  if (value.is_object()) {
    for (const auto& [key, item] : value.items()) {
      const std::string found = first_non_finite(item, path.empty() ? key : path + "." + key);
      if (!found.empty()) return found;
    }
  }
  if (value.is_array()) {
    for (std::size_t i = 0; i < value.size(); ++i) {
      const std::string found = first_non_finite(value[i], path + "[" + std::to_string(i) + "]");
      if (!found.empty()) return found;
    }
  }
  return "";
}

struct LoopState {
  int case_index = 0;
  std::vector<std::vector<double>> rows;
  std::vector<CaseRecord> cases;
  std::vector<std::pair<double, std::string>> frames;
  double time_offset = 0.0;          // simulated time of the finished cases (frame times)
  KineticEnergyWatch kinetic_watch;  // of the case in progress
};

// The frame file names of frame `index`: soil particles, and wall particles.
std::string frame_name(std::size_t index) {
  char name[64];
  std::snprintf(name, sizeof name, "particles_%06zu.vtp", index);
  return name;
}
std::string wall_frame_name(const std::string& particle_frame) {
  return "walls" + particle_frame.substr(particle_frame.find('_'));
}

template <int D>
void write_checkpoint(const std::string& path, const Scene<D>& scene, const LoopState& state,
                      const Engine<D>* engine) {
  using namespace binary;
  std::ostringstream out(std::ios::binary);
  put(out, kLoopMagic);
  put(out, kLoopVersion);
  put_string(out, scene.fingerprint());
  put(out, state.case_index);
  put(out, state.time_offset);
  put(out, static_cast<unsigned long long>(state.rows.size()));
  for (const auto& row : state.rows) put_vector(out, row);
  put_vector(out, state.cases);
  put(out, static_cast<unsigned long long>(state.frames.size()));
  for (const auto& frame : state.frames) {
    put(out, frame.first);
    put_string(out, frame.second);
  }
  scene.save(out);
  state.kinetic_watch.save(out);
  const bool has_engine = engine != nullptr;
  put(out, has_engine);
  if (has_engine) engine->save(out);
  write_atomically(path, out.str());
}

// Reads a checkpoint; returns the engine of the case it stopped in (restored), or null when the
// checkpoint was written between cases or after the last.
template <int D>
std::unique_ptr<Engine<D>> read_checkpoint(const std::string& directory, Scene<D>& scene,
                                           LoopState& state) {
  using namespace binary;
  const std::string path = directory + "/checkpoint.bin";
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw InputError("sph --resume: expected a checkpoint at " + path +
                     " (written by an earlier run of this scene into that folder), found none");
  }
  unsigned long long magic = 0;
  int version = 0;
  get(in, magic);
  get(in, version);
  if (magic != kLoopMagic || version != kLoopVersion) {
    throw InputError("sph --resume: " + path + " is not a shearband checkpoint of version " +
                     std::to_string(kLoopVersion));
  }
  std::string fingerprint;
  get_string(in, fingerprint);
  if (fingerprint != scene.fingerprint()) {
    throw InputError("sph --resume: " + path + " was written for another scene or resolution: " +
                     "expected '" + scene.fingerprint() + "', found '" + fingerprint + "'");
  }
  get(in, state.case_index);
  get(in, state.time_offset);
  unsigned long long rows = 0;
  get(in, rows);
  state.rows.resize(rows);
  for (auto& row : state.rows) get_vector(in, row, scene.columns().size() + 2);
  get_vector(in, state.cases);
  unsigned long long frames = 0;
  get(in, frames);
  state.frames.resize(frames);
  for (auto& frame : state.frames) {
    get(in, frame.first);
    get_string(in, frame.second);
  }
  scene.restore(in);
  state.kinetic_watch.restore(in);
  bool has_engine = false;
  get(in, has_engine);
  if (!has_engine) return nullptr;
  std::unique_ptr<Engine<D>> engine = scene.build(state.case_index);
  engine->restore(in);
  return engine;
}

// The kinetic energy watch (watchdogs.hpp): windows of 10 steps, three in a row.
constexpr long kKineticWindow = 10;
constexpr int kKineticWindows = 3;

// Bytes per particle of the engine with its neighbour lists (structure of arrays, integrator
// scratch, pair caches of about 12 pairs per particle in 2D and 45 in 3D).
double bytes_per_particle(int dimension) {
  return dimension == 2 ? 2048.0 : 5120.0;
}

}  // namespace

std::string history_text(const std::vector<std::string>& columns,
                         const std::vector<std::vector<double>>& rows, bool numbered) {
  std::ostringstream text;
  text << std::setprecision(12);
  const std::size_t first = numbered ? 0 : 1;
  text << (numbered ? "case,time" : "time");
  for (const auto& column : columns) text << ',' << column;
  text << '\n';
  for (const auto& row : rows) {
    for (std::size_t c = first; c < row.size(); ++c) {
      if (c > first) text << ',';
      if (c == 0) {
        text << static_cast<long>(row[c]);
      } else {
        text << row[c];
      }
    }
    text << '\n';
  }
  return text.str();
}

namespace {
template <int D>
nlohmann::json run_cases(Scene<D>& scene, const RunOptions& options) {
  namespace fs = std::filesystem;
  const RunSettings& settings = scene.run_settings();
  const std::size_t estimate = scene.estimated_particles();
  if (estimate > static_cast<std::size_t>(settings.max_particles)) {
    std::ostringstream message;
    message << "[run] max_particles: the scene needs about " << estimate << " particles ("
            << std::setprecision(3) << estimate * bytes_per_particle(D) / 1e9
            << " GB), expected at most " << settings.max_particles
            << " (raise [run] max_particles or the spacing)";
    throw InputError(message.str());
  }
  use_threads(settings.threads);
  fs::create_directories(options.directory);
  const std::string dir = options.directory + "/";
  const std::string checkpoint = dir + "checkpoint.bin";
  LoopResult result;
  LoopState state;
  state.kinetic_watch =
      KineticEnergyWatch(settings.kinetic_energy_growth, kKineticWindow, kKineticWindows);
  std::unique_ptr<Engine<D>> engine;
  if (!options.resume.empty()) {
    engine = read_checkpoint(options.resume, scene, state);
    result.resumed = true;
    for (const CaseRecord& record : state.cases) result.resumed_at_step += record.steps;
    if (engine) result.resumed_at_step += engine->steps();
  }
  InterruptGuard signals;  // the loop stops at the end of the step it is in
  io::Progress progress("sph", "steps", options.progress);
  const auto start = std::chrono::steady_clock::now();
  auto last_checkpoint = start;
  const std::clock_t cpu_start = std::clock();
  const std::vector<std::string> columns = scene.columns();
  const std::size_t width = columns.size() + 2;
  // Steps of every case, for the progress line.
  std::vector<long> case_steps(scene.cases(), 0);
  long total_steps = 0;
  Eigen::Matrix<double, D, 1> low, high;
  bool wall_frames = false;
  // Where a run stopped, for its message and summary: the scene's first history column (the
  // axial strain of a specimen, the shear strain of simple shear) at the last recorded row.
  auto loading_reached = [&]() {
    std::ostringstream text;
    if (!state.rows.empty() && !columns.empty()) {
      text << std::setprecision(6) << columns.front() << " = " << state.rows.back()[2] << ", ";
    }
    return text.str();
  };

  auto finish_outputs = [&]() {
    result.rows = state.rows;
    result.cases = state.cases;
    result.wall_time =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    result.cpu_time = double(std::clock() - cpu_start) / CLOCKS_PER_SEC;
    nlohmann::json summary;
    long steps = 0;
    std::size_t particles = 0, wall_particles = 0;
    for (const CaseRecord& record : result.cases) {
      steps += record.steps;
      particles = std::max(particles, record.particles);
      wall_particles = std::max(wall_particles, record.wall_particles);
    }
    if (engine) {
      steps += engine->steps();
      particles = std::max(particles, engine->particles().soil_count);
      wall_particles =
          std::max(wall_particles, engine->particles().size() - engine->particles().soil_count);
    }
    summary["scene"] = scene.name();
    summary["status"] = result.status;
    if (result.status != "finished") {
      summary["reason"] = result.reason;
      summary["stopped_at"] = {
          {"case", result.case_index}, {"step", result.step}, {"time", result.time}};
      if (!result.watchdog.empty()) summary["stopped_at"]["watchdog"] = result.watchdog;
      if (!state.rows.empty() && !columns.empty()) {
        summary["stopped_at"][columns.front()] = state.rows.back()[2];
      }
    }
    summary["dimension"] = D;
    summary["model"] = std::string(scene.model().name());
    summary["cases"] = scene.cases();
    summary["particles"] = particles;
    summary["wall_particles"] = wall_particles;
    summary["steps"] = steps;
    summary["time_step"] = !result.cases.empty() ? result.cases.front().time_step
                           : engine              ? engine->time_step()
                                                 : 0.0;
    double simulated = engine ? engine->time() : 0.0;
    for (const CaseRecord& record : result.cases) simulated += record.time;
    summary["simulated_time"] = simulated;
    summary["neighbour_rebuilds"] = result.neighbour_rebuilds;
    summary["particle_reorders"] = result.particle_reorders;
    summary["wall_time"] = result.wall_time;
    summary["cpu_time"] = result.cpu_time;
    // Throughput of this session (after a resume, of the steps run since).
    const double wall = result.wall_time, cpu = result.cpu_time;
    summary["particle_steps_per_second"] = wall > 0 ? result.session_particle_steps / wall : 0.0;
    summary["all_particle_steps_per_second"] =
        wall > 0 ? result.session_all_particle_steps / wall : 0.0;
    summary["particle_steps_per_cpu_second"] = cpu > 0 ? result.session_particle_steps / cpu : 0.0;
    summary["resumed"] = result.resumed;
    if (result.resumed) summary["resumed_at_step"] = result.resumed_at_step;
    summary.update(scene.summary(result));
    write_atomically(dir + "history.csv",
                     history_text(columns, result.rows, scene.numbered_cases()));
    if (settings.frames > 0) {
      write_atomically(dir + "particles.pvd", vtp::collection(state.frames));
      if (wall_frames) {
        std::vector<std::pair<double, std::string>> walls = state.frames;
        for (auto& frame : walls) frame.second = wall_frame_name(frame.second);
        write_atomically(dir + "walls.pvd", vtp::collection(walls));
      }
    }
    scene.write_data(result, options.directory);
    if (settings.plots) summary["figures"] = scene.write_outputs(result, options.directory);
    write_atomically(dir + "summary.json", summary.dump(2) + "\n");
    return summary;
  };
  auto stop = [&](const std::string& status, const std::string& reason) {
    result.status = status;
    result.reason = reason;
    result.case_index = state.case_index;
    result.step = engine ? engine->steps() : 0;
    result.time = engine ? engine->time() : 0.0;
    if (engine) {
      result.neighbour_rebuilds = engine->neighbour_rebuilds();
      result.particle_reorders = engine->reorders();
      scene.finish_case(state.case_index, *engine);
    }
    return finish_outputs();
  };

  for (; state.case_index < scene.cases(); ++state.case_index) {
    const int k = state.case_index;
    auto record = [&]() {
      std::vector<double> row(width, 0.0);
      row[0] = k;
      row[1] = engine->time();
      scene.measure(k, *engine, row.data() + 2);
      state.rows.push_back(std::move(row));
    };
    auto frame = [&]() {
      const std::string name = frame_name(state.frames.size());
      write_atomically(dir + name,
                       particle_frame(*engine, settings.fields, scene.frame_fields(*engine)));
      const std::string walls = wall_frame(*engine);
      if (!walls.empty()) write_atomically(dir + wall_frame_name(name), walls);
      state.frames.emplace_back(state.time_offset + engine->time(), name);
    };
    if (!engine) {
      engine = scene.build(k);
      engine->evaluate_rates();  // wall reactions of the initial state
      state.kinetic_watch.reset();
      if constexpr (D == 2) {
        if (options.on_case_start) options.on_case_start(k, *engine);
      }
      record();
      if (settings.frames > 0) frame();
    }
    wall_frames = wall_frames || engine->particles().size() > engine->particles().soil_count;
    // The kinetic energy watch's floor: round-off motion of a soil at rest does not count.
    const double kinetic_floor =
        1e-9 * std::max(elastic_energy_scale(*engine), std::abs(engine->internal_work()));
    {
      // The domain: the initial bounding box of every particle, grown by its size on each side.
      const auto& position = engine->particles().position;
      low = high = position.front();
      for (const auto& r : position) {
        low = low.cwiseMin(r);
        high = high.cwiseMax(r);
      }
      const double size = (high - low).maxCoeff();
      low.array() -= size;
      high.array() += size;
    }
    const long steps =
        std::max(1L, static_cast<long>(std::ceil(scene.duration(k) / engine->time_step())));
    const long history_every = std::max(1L, steps / 2000);
    const long checkpoint_every =
        settings.checkpoint_every > 0 ? settings.checkpoint_every : std::max(1L, steps / 10);
    const std::size_t soil = engine->particles().soil_count, all = engine->particles().size();
    case_steps[k] = steps;
    total_steps = 0;
    long done_before = 0;
    for (int c = 0; c < scene.cases(); ++c) {
      total_steps += case_steps[c] > 0 ? case_steps[c] : steps;  // later cases: as this one
      if (c < k) done_before += state.cases[c].steps;
    }
    const std::string label = scene.cases() > 1 ? scene.name() + " case " + std::to_string(k + 1) +
                                                      "/" + std::to_string(scene.cases()) + ", "
                                                : scene.name() + ", ";
    for (long step = engine->steps() + 1; step <= steps; ++step) {
      scene.move_boundaries(k, *engine);
      try {
        engine->step();
      } catch (const NumericalError& error) {
        // The engine commits nothing from a failed step: the checkpoint is the last good state.
        write_checkpoint(checkpoint, scene, state, engine.get());
        std::ostringstream message;
        message << error.what() << " (" << loading_reached() << "case " << k + 1
                << " of the last history row); outputs up to the last good step and a checkpoint "
                << "are in " << options.directory;
        stop("failed", message.str());
        throw NumericalError(message.str());
      }
      ++result.session_steps;
      result.session_particle_steps += double(soil);
      result.session_all_particle_steps += double(all);
      std::string alarm = watchdog(*engine, low, high);
      if (alarm.empty()) alarm = time_step_watchdog(*engine, settings.time_step_fraction);
      if (alarm.empty()) {
        alarm = state.kinetic_watch.observe(engine->kinetic_energy(), kinetic_floor);
      }
      if (!alarm.empty()) {
        record();
        result.watchdog = alarm.substr(alarm.find('\'') + 1);
        result.watchdog = result.watchdog.substr(0, result.watchdog.find('\''));
        std::ostringstream message;
        message << "sph: " << scene.name() << ": " << alarm << "; stopped at step " << step
                << " (t = " << engine->time() << " s, " << loading_reached() << "case " << k + 1
                << "); outputs up to this step and a checkpoint are in " << options.directory;
        write_checkpoint(checkpoint, scene, state, engine.get());
        stop("failed", message.str());
        throw NumericalError(message.str());
      }
      scene.after_step(k, *engine);
      if (options.on_step) options.on_step(step);
      // The case ends at its duration, or earlier when the scene says it is over.
      const bool complete = step == steps || scene.case_complete(k);
      if (step % history_every == 0 || complete) record();
      // `frames` frames per case after the initial one, the last at the end: a frame whenever
      // step * frames / steps reaches the next whole number (stateless, so a resumed run writes
      // the same frames), and one at an early end.
      const long frames = settings.frames;
      if (frames > 0 && ((step * frames) / steps != ((step - 1) * frames) / steps || complete)) {
        frame();
      }
      const auto now = std::chrono::steady_clock::now();
      const bool minutes_due = settings.checkpoint_minutes > 0.0 &&
                               std::chrono::duration<double>(now - last_checkpoint).count() >=
                                   60.0 * settings.checkpoint_minutes;
      if ((step % checkpoint_every == 0 || minutes_due) && !complete) {
        write_checkpoint(checkpoint, scene, state, engine.get());
        last_checkpoint = now;
      }
      const bool session_limit = result.session_steps == options.stop_after_steps;
      if ((interrupt_signal() != 0 || session_limit) && !complete) {
        write_checkpoint(checkpoint, scene, state, engine.get());
        std::ostringstream message;
        message << "sph: " << scene.name() << " interrupted "
                << (interrupt_signal() ? "by signal " + std::to_string(interrupt_signal())
                                       : std::string("after the requested steps"))
                << " at step " << step << " of " << steps << " (t = " << engine->time()
                << " s, case " << k + 1 << "); continue with --resume " << options.directory;
        nlohmann::json summary = stop("interrupted", message.str());
        if (session_limit) return summary;
        throw NumericalError(message.str());
      }
      progress.update(label, done_before + step, total_steps, result.session_steps);
      if (complete) break;
    }
    if constexpr (D == 2) {
      if (options.on_case_end) options.on_case_end(k, *engine);
    }
    scene.finish_case(k, *engine);
    CaseRecord done;
    done.steps = engine->steps();
    done.time_step = engine->time_step();
    done.time = engine->time();
    done.particles = soil;
    done.wall_particles = all - soil;
    state.cases.push_back(done);
    result.neighbour_rebuilds += engine->neighbour_rebuilds();
    result.particle_reorders += engine->reorders();
    state.time_offset += engine->time() + engine->time_step();  // frame times stay increasing
    engine.reset();
    LoopState between = state;
    ++between.case_index;
    write_checkpoint(checkpoint, scene, between, static_cast<const Engine<D>*>(nullptr));
    if (options.stop_after_steps > 0 && result.session_steps >= options.stop_after_steps &&
        state.case_index + 1 < scene.cases()) {
      ++state.case_index;
      return stop("interrupted", "stopped after the requested steps, between cases");
    }
  }
  nlohmann::json summary = finish_outputs();
  // A summary value that is not finite (a stress of 1e300 squared) is a failure, never a pass.
  const std::string non_finite = first_non_finite(summary);
  if (!non_finite.empty()) {
    const std::string message = "sph: " + scene.name() + ": the summary value " + non_finite +
                                " is not finite; the run's outputs are in " + options.directory;
    stop("failed", message);
    throw NumericalError(message);
  }
  return summary;
}
}  // namespace

template <int D>
nlohmann::json run_loop(Scene<D>& scene, const RunOptions& options) {
  if (!scene.run_settings().localisation) return run_cases(scene, options);
  LocalisedScene<D> localised(scene);
  return run_cases<D>(localised, options);
}

template nlohmann::json run_loop<2>(Scene<2>&, const RunOptions&);
template nlohmann::json run_loop<3>(Scene<3>&, const RunOptions&);

}  // namespace shearband::sph
