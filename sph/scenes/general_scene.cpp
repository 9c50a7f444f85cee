// The general scene's runs (general_scene.hpp): the staged collapse and the strength-reduction
// search on one scene class; the scene files' keys are read in general_input.cpp (and, for the
// slope preset, slope_scene.cpp).
#include "sph/scenes/general_scene.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <sstream>

#include "core/constants.hpp"
#include "core/errors.hpp"
#include "models/mohr_coulomb.hpp"
#include "sph/analysis/collapse_measures.hpp"
#include "sph/analysis/failure_surface.hpp"
#include "sph/binary_io.hpp"
#include "sph/output.hpp"
#include "sph/run_loop.hpp"
#include "sph/scenes/gravity_scene_support.hpp"
#include "sph/scenes/scene_support.hpp"

namespace shearband::sph {

namespace {
// The measures of a row, in the order of general_history_columns().
enum Measure { kKinetic, kPotential, kWork, kControl, kLargest, kFront, kHeight, kMeasures };
}  // namespace

const std::vector<std::string>& general_history_columns() {
  static const std::vector<std::string> columns = {"kinetic_energy",
                                                   "potential_energy",
                                                   "internal_work",
                                                   "control_displacement",
                                                   "max_displacement",
                                                   "front",
                                                   "height"};
  return columns;
}

void read_general_analysis(Config& config, GeneralSpec& spec, double height) {
  ConfigSection section = config.section("analysis");
  spec.analysis = section.choice("mode", {"collapse", "strength-reduction"}) == "collapse"
                      ? GeneralAnalysis::collapse
                      : GeneralAnalysis::strength_reduction;
  const Range settle_range = spec.scene == "slope" ? Range::positive() : Range::non_negative();
  spec.settle_duration = section.number_or("settle_duration", 1.0, settle_range);
  spec.duration = section.number_or("duration", 5.0, Range::positive());
  spec.trial_duration = section.number_or("trial_duration", 2.0, Range::positive());
  auto& search = spec.search;
  search.tolerance = section.number_or("tolerance", search.tolerance, Range::positive());
  search.lower = section.number_or("lower", search.lower, Range::positive());
  search.upper = section.number_or("upper", search.upper, Range::positive());
  search.max_trials = static_cast<int>(section.integer_or("max_trials", search.max_trials, 2, 200));
  analysis::validate(search, config.source_name() + ": [analysis]");
  auto& criterion = spec.criterion;
  criterion.window = section.number_or("window", 0.5, Range::positive());
  criterion.kinetic_energy_ratio_threshold = section.number_or(
      "kinetic_energy_ratio", criterion.kinetic_energy_ratio_threshold, Range::positive());
  criterion.growth_ratio =
      section.number_or("growth_ratio", criterion.growth_ratio, Range::positive());
  criterion.displacement_floor =
      section.number_or("displacement_floor", 0.01 * spec.physics.spacing, Range::non_negative());
  criterion.runaway_displacement =
      section.number_or("runaway_displacement", 0.1 * height, Range::positive());
  analysis::validate(criterion, config.source_name() + ": [analysis]");
  if (spec.analysis == GeneralAnalysis::strength_reduction &&
      spec.trial_duration < criterion.window) {
    section.fail("trial_duration", "expected a trial at least one window (" +
                                       std::to_string(criterion.window) + " s) long, found " +
                                       std::to_string(spec.trial_duration));
  }
  spec.band_fraction = section.number_or("band_fraction", spec.band_fraction, Range::open(0, 1));
  spec.rest = read_rest_settings(config, spec.physics, height);
  spec.runout_thickness = read_runout_thickness(config, height);
}

double read_runout_thickness(Config& config, double height) {
  // Finite: an infinite thickness would be written to the summary, and fail the run there.
  return config.section_or_empty("analysis")
      .number_or("runout_thickness", height / 5.0,
                 Range::open(0.0, std::numeric_limits<double>::infinity()));
}

analysis::RestSettings read_rest_settings(Config& config, const PhysicsSettings& physics,
                                          double height) {
  ConfigSection section = config.section_or_empty("analysis");
  analysis::RestSettings rest;
  rest.enabled = section.boolean_or("stop_at_rest", rest.enabled);
  rest.kinetic_energy_ratio = section.number_or("rest_kinetic_energy_ratio",
                                                rest.kinetic_energy_ratio, Range::open(0.0, 1.0));
  rest.window = section.number_or("rest_window", std::sqrt(height / physics.gravity.acceleration),
                                  Range::positive());
  // In spacings in the file: the deposit measure moves in steps of about one (docs/slopes.md).
  rest.deposit_change =
      physics.spacing * section.number_or("rest_deposit_change", 0.5, Range::positive());
  return rest;
}

std::vector<double> read_snapshots(Config& config) {
  ConfigSection output = config.section_or_empty("output");
  if (!output.has("snapshots")) return {};
  std::vector<double> times = output.numbers("snapshots", Range::non_negative());
  for (std::size_t k = 1; k < times.size(); ++k) {
    if (!(times[k] > times[k - 1])) {
      output.fail("snapshots", "expected increasing times, found " + std::to_string(times[k]) +
                                   " after " + std::to_string(times[k - 1]));
    }
  }
  return times;
}

namespace {

// One stage of a run: damped (equilibrium under gravity, gates in place) or free.
struct Stage {
  double duration = 0.0;
  bool damped = false;
  bool gates = false;
};

double soil_mass(const Particles<2>& particles) {
  double mass = 0.0;
  for (std::size_t i = 0; i < particles.soil_count; ++i) mass += particles.mass[i];
  return mass;
}

MaterialTable table_of(const std::vector<std::shared_ptr<const Model>>& models,
                       const GeneralSpec& spec) {
  MaterialTable table;
  for (std::size_t k = 0; k < models.size(); ++k) {
    // One material keeps the engine's reference density, as the one-model engine does.
    const double density =
        spec.domain.densities.empty() ? spec.physics.density : spec.domain.densities[k];
    table.add(models[k], density);
  }
  return table;
}

// The x-y positions, deviatoric strain (thesis §4.4.1) and displacement of every soil particle.
std::string snapshot_csv(const Particles<2>& particles) {
  std::ostringstream text;
  text << std::setprecision(10) << "x,y,deviatoric_strain,displacement,material\n";
  for (std::size_t i = 0; i < particles.soil_count; ++i) {
    text << particles.position[i].x() << ',' << particles.position[i].y() << ','
         << deviatoric_strain(particles.strain[i]) << ',' << particles.displacement[i].norm() << ','
         << particles.material[i] << '\n';
  }
  return text.str();
}

std::string snapshot_name(std::size_t k) {
  char name[32];
  std::snprintf(name, sizeof name, "snapshot_%02zu", k + 1);
  return name;
}

// The general description under one set of models (a trial's strength, or the materials
// themselves) through `stages`.
class GeneralScene final : public Scene<2> {
 public:
  GeneralScene(const GeneralSpec& spec, std::vector<std::shared_ptr<const Model>> models,
               std::vector<Stage> stages, std::string directory, double factor)
      : spec_(spec),
        models_(std::move(models)),
        stages_(std::move(stages)),
        directory_(std::move(directory)),
        factor_(factor),
        rest_(spec.rest) {
    for (const std::string& name : spec_.history) {
      const auto& all = general_history_columns();
      const auto found = std::find(all.begin(), all.end(), name);
      if (found == all.end()) throw std::logic_error("general scene: no history column " + name);
      selected_.push_back(static_cast<int>(found - all.begin()));
    }
  }
  std::string name() const override { return spec_.scene; }
  std::string fingerprint() const override {
    std::ostringstream text;
    text << std::setprecision(17) << spec_.scene << " dx=" << spec_.physics.spacing
         << " h/dx=" << spec_.physics.smoothing_ratio << " courant=" << spec_.physics.courant << ' '
         << spec_.description << " k0=" << spec_.domain.earth_pressure_coefficient << " materials=";
    for (std::size_t k = 0; k < spec_.materials.size(); ++k) {
      text << spec_.materials[k].name << ':' << models_[k]->name() << ':'
           << models_[k]->elastic().young() << ',';
    }
    const analysis::RestSettings& rest = spec_.rest;
    if (stops_at_rest()) {
      text << " rest=" << rest.kinetic_energy_ratio << ',' << rest.window << ','
           << rest.deposit_change;
    }
    text << " factor=" << factor_ << " stages=";
    for (const Stage& stage : stages_) {
      text << stage.duration << (stage.damped ? 'd' : 'f') << (stage.gates ? "g" : "");
    }
    return text.str();
  }
  const Model& model() const override { return *models_.front(); }
  const RunSettings& run_settings() const override { return spec_.run; }
  int cases() const override { return static_cast<int>(stages_.size()); }
  bool numbered_cases() const override { return stages_.size() > 1; }
  std::size_t estimated_particles() const override {
    const double dx = spec_.physics.spacing;
    const double layers = std::ceil(2.0 * spec_.physics.smoothing_ratio) + 1.0;
    double soil = static_cast<double>(spec_.domain.points.size()), walls = 0.0;
    for (const auto& region : spec_.domain.regions) soil += geometry::area(region) / (dx * dx);
    for (const auto& wall : spec_.domain.walls) {
      for (std::size_t k = 0; k + 1 < wall.points.size(); ++k) {
        walls += layers * ((wall.points[k + 1] - wall.points[k]).norm() / dx + 2.0 * layers);
      }
    }
    return static_cast<std::size_t>(soil + walls);
  }
  std::unique_ptr<Engine<2>> build(int k) override {
    const double dx = spec_.physics.spacing;
    scenes::DomainParticles domain = scenes::build_domain(
        spec_.domain, dx, spec_.physics.smoothing_ratio * dx, spec_.physics.density,
        spec_.physics.gravity.acceleration, stages_[k].gates);
    auto& particles = domain.particles;
    if (k == 0) {
      extent_ = analysis::deposit_extent(scenes::soil_positions(particles), frame());
      initial_profile_ = deposit(particles).profile;
      initial_mass_ = soil_mass(particles);
      control_ = nearest_soil(particles, spec_.control_point);
    } else {
      carry_over(particles);  // the next stage starts where the last one ended
    }
    PhysicsSettings physics = spec_.physics;
    physics.damping.enabled = stages_[k].damped;
    return scenes::make_gravity_engine(physics, table_of(models_, spec_), std::move(domain));
  }
  double duration(int k) const override { return stages_[k].duration; }
  std::vector<std::string> columns() const override { return spec_.history; }
  void measure(int, const Engine<2>& engine, double* out) override {
    const auto& particles = engine.particles_as_built();  // control_ is a built index
    const scenes::EnergyBudget energy = scenes::energy_budget(engine);
    const analysis::CollapseMeasures measures = deposit(particles);
    double all[kMeasures];
    all[kKinetic] = energy.kinetic;
    all[kPotential] = energy.potential;
    all[kWork] = energy.internal_work;
    all[kControl] = particles.displacement[control_].norm();
    all[kLargest] = analysis::max_displacement(
        {particles.displacement.begin(), particles.displacement.begin() + particles.soil_count});
    all[kFront] = measures.front;
    all[kHeight] = measures.final_height;
    largest_displacement_ = std::max(largest_displacement_, all[kLargest]);
    for (std::size_t j = 0; j < selected_.size(); ++j) out[j] = all[selected_[j]];
  }
  void after_step(int k, const Engine<2>& engine) override {
    if (k + 1 != cases()) return;
    while (next_snapshot_ < spec_.snapshots.size() &&
           engine.time() >= spec_.snapshots[next_snapshot_] - 0.5 * engine.time_step()) {
      write_snapshot(next_snapshot_, engine);
      ++next_snapshot_;
    }
    observe_rest(engine);
  }
  bool case_complete(int k) const override { return k + 1 == cases() && rest_.at_rest(); }
  void finish_case(int k, const Engine<2>& engine) override {
    // The next stage's engine is built in the scene's numbering.
    const auto& particles = engine.particles_as_built();
    const std::size_t soil = particles.soil_count;
    carried_.assign(particles.position.begin(), particles.position.begin() + soil);
    carried_velocity_.assign(particles.velocity.begin(), particles.velocity.begin() + soil);
    carried_displacement_.assign(particles.displacement.begin(),
                                 particles.displacement.begin() + soil);
    carried_density_.assign(particles.density.begin(), particles.density.begin() + soil);
    carried_state_.assign(particles.state.begin(), particles.state.begin() + soil);
    carried_strain_.assign(particles.strain.begin(), particles.strain.begin() + soil);
    if (k + 1 < cases()) return;
    std::vector<double> strain(soil);
    double largest = 0.0;
    for (std::size_t i = 0; i < soil; ++i) {
      strain[i] = deviatoric_strain(particles.strain[i]);
      largest = std::max(largest, strain[i]);
    }
    largest_strain_ = largest;
    band_ = analysis::failure_surface(scenes::soil_positions(particles), strain,
                                      spec_.band_fraction * largest, spec_.physics.spacing, 0.0);
    measures_ = deposit(particles);
    final_mass_ = soil_mass(particles);
    write_atomically(directory_ + "/failure_surface.csv", analysis::failure_surface_csv(band_));
    write_atomically(directory_ + "/free_surface_profile.csv",
                     analysis::profile_csv(measures_.profile));
    write_atomically(directory_ + "/initial_profile.csv", analysis::profile_csv(initial_profile_));
  }
  nlohmann::json summary(LoopResult& result) override {
    nlohmann::json summary = spec_.preset_keys;
    summary["analysis"] =
        spec_.analysis == GeneralAnalysis::collapse ? "collapse" : "strength-reduction trial";
    summary["strength_factor"] = factor_;
    summary["control_point"] = {spec_.control_point.x(), spec_.control_point.y()};
    // The rows of the last stage: the free run of a collapse, the whole of a trial.
    const int last = cases() - 1;
    std::vector<const std::vector<double>*> rows;
    for (const auto& row : result.rows) {
      if (static_cast<int>(row[0]) == last) rows.push_back(&row);
    }
    summary["max_displacement"] = largest_displacement_;
    const int control = column(kControl);
    if (control >= 0 && !rows.empty()) summary["control_displacement"] = (*rows.back())[control];
    summary["runout"] = measures_.runout;
    if (spec_.runout_reference > 0.0) {
      summary["runout_ratio"] = measures_.runout / spec_.runout_reference;  // Delta L / L0
    }
    summary["runout_direction"] = measures_.direction > 0 ? "+x" : "-x";
    summary["front"] = measures_.front;
    // null, as an unconverged factor of safety, when the deposit is nowhere that thick: a NaN
    // would fail the run (run_loop.cpp).
    const auto defined = [](double value) {
      return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
    };
    summary["runout_thickness"] = spec_.runout_thickness;
    summary["front_at_thickness"] = defined(measures_.front_at_thickness);
    summary["runout_at_thickness"] = defined(measures_.runout_at_thickness);
    summary["final_height"] = measures_.final_height;
    summary["height_at_wall"] = measures_.height_at_wall;
    summary["deposit_particles"] = measures_.deposit_count;
    summary["ejected_particles"] = measures_.ejected_count;
    summary["largest_deviatoric_strain"] = largest_strain_;
    summary["failure_surface"] = "failure_surface.csv";
    summary["band_columns"] = band_.size();
    summary["initial_mass"] = initial_mass_;
    summary["final_mass"] = final_mass_;
    summary["profile"] = "free_surface_profile.csv";
    summary["initial_profile"] = "initial_profile.csv";
    summary["materials"] = spec_.materials.size();
    add_energy_keys(rows, summary);
    if (spec_.analysis == GeneralAnalysis::collapse && result.status == "finished") {
      add_stop_keys(rows, summary);
    }
    nlohmann::json snapshots = nlohmann::json::array();
    for (std::size_t k = 0; k < next_snapshot_; ++k) {
      snapshots.push_back({{"time", spec_.snapshots[k]}, {"file", snapshot_name(k) + ".csv"}});
    }
    if (!spec_.snapshots.empty()) summary["snapshots"] = snapshots;
    if (spec_.analysis == GeneralAnalysis::collapse) return summary;
    const int kinetic = column(kKinetic);
    if (kinetic < 0 || control < 0) {
      throw std::logic_error("strength reduction needs kinetic_energy and control_displacement");
    }
    analysis::FailureMonitor monitor(spec_.criterion);
    for (const auto* row : rows) monitor.add({(*row)[1], (*row)[kinetic], (*row)[control]});
    const analysis::TrialEvidence evidence = monitor.evidence();
    summary["verdict"] = analysis::to_string(monitor.verdict());
    summary["evidence"] = {{"window_kinetic_energy_ratio", evidence.window_kinetic_energy_ratio},
                           {"first_increment", evidence.first_increment},
                           {"second_increment", evidence.second_increment},
                           {"kinetic_energy_failed", evidence.kinetic_energy_failed},
                           {"displacement_failed", evidence.displacement_failed},
                           {"runaway", evidence.runaway}};
    return summary;
  }
  nlohmann::json write_outputs(const LoopResult&, const std::string& directory) override {
    nlohmann::json figures = nlohmann::json::array();
    const std::string file = spec_.scene + ".png";
    if (run_gnuplot(profile_script(directory), directory + "/" + file)) figures.push_back(file);
    for (std::size_t k = 0; k < next_snapshot_; ++k) {
      const std::string png = snapshot_name(k) + ".png";
      if (run_gnuplot(snapshot_script(directory, k), directory + "/" + png)) {
        figures.push_back(png);
      }
    }
    return figures;
  }
  void save(std::ostream& out) const override { binary::save_fields(out, *this); }
  void restore(std::istream& in) override { binary::restore_fields(in, *this); }
  // The checkpoint's fields, one list for both directions (binary_io.hpp).
  template <class Self, class Archive>
  static void fields(Self& self, Archive& archive) {
    archive(self.control_);
    archive(self.extent_.first);
    archive(self.extent_.second);
    archive(self.largest_displacement_);
    archive(self.initial_mass_);
    archive(self.next_snapshot_);
    archive(self.initial_profile_);
    archive(self.carried_);
    archive(self.carried_velocity_);
    archive(self.carried_displacement_);
    archive(self.carried_density_);
    archive(self.carried_state_);
    archive(self.carried_strain_);
    analysis::RestCriterion::fields(self.rest_, archive);
  }

 private:
  static std::size_t nearest_soil(const Particles<2>& particles, const Eigen::Vector2d& point) {
    std::size_t best = 0;
    for (std::size_t i = 1; i < particles.soil_count; ++i) {
      if ((particles.position[i] - point).squaredNorm() <
          (particles.position[best] - point).squaredNorm()) {
        best = i;
      }
    }
    return best;
  }
  void carry_over(Particles<2>& particles) const {
    for (std::size_t i = 0; i < particles.soil_count; ++i) {
      particles.position[i] = carried_[i];
      particles.velocity[i] = carried_velocity_[i];
      particles.displacement[i] = carried_displacement_[i];
      particles.density[i] = carried_density_[i];
      particles.state[i] = carried_state_[i];
      particles.strain[i] = carried_strain_[i];
    }
  }
  analysis::DepositFrame frame() const {
    analysis::DepositFrame frame;
    frame.spacing = spec_.physics.spacing;
    frame.thickness = spec_.runout_thickness;
    return frame;
  }
  // The main deposit spreading from its extent at t = 0 towards +x or -x, whichever edge has
  // advanced further; heights are above y = 0.
  analysis::CollapseMeasures deposit(const Particles<2>& particles) const {
    return analysis::measure_spreading(scenes::soil_positions(particles), extent_.first,
                                       extent_.second, frame());
  }
  // The position of a measure in the rows (after case and time), -1 when it is not written.
  int column(Measure measure) const {
    const auto found = std::find(selected_.begin(), selected_.end(), static_cast<int>(measure));
    return found == selected_.end() ? -1 : static_cast<int>(found - selected_.begin()) + 2;
  }
  // Without damping, kinetic + potential + stress work can only fall; its largest rise above
  // the start of the last stage and the final kinetic energy over its peak say whether the run
  // is sound and over.
  void add_energy_keys(const std::vector<const std::vector<double>*>& rows,
                       nlohmann::json& summary) const {
    const int kinetic = column(kKinetic), potential = column(kPotential), work = column(kWork);
    if (kinetic < 0 || potential < 0 || work < 0) return;
    double rise = 0.0, peak_kinetic = 0.0;
    if (!rows.empty()) {
      const auto total = [&](const std::vector<double>& row) {
        return row[kinetic] + row[potential] + row[work];
      };
      const double start = total(*rows.front());
      for (const auto* row : rows) {
        rise = std::max(rise, total(*row) - start);
        peak_kinetic = std::max(peak_kinetic, (*row)[kinetic]);
      }
      summary["released_potential_energy"] = (*rows.front())[potential] - (*rows.back())[potential];
      summary["final_kinetic_ratio"] =
          peak_kinetic > 0 ? (*rows.back())[kinetic] / peak_kinetic : 0.0;
    }
    summary["energy_rise"] = rise;
  }
  // The at-rest stop is the collapse's: a strength-reduction trial is judged over its whole
  // duration.
  bool stops_at_rest() const {
    return spec_.analysis == GeneralAnalysis::collapse && spec_.rest.enabled;
  }
  // The free run's kinetic energy every step, its deposit kRestChecks times a window.
  void observe_rest(const Engine<2>& engine) {
    if (!stops_at_rest()) return;
    constexpr double kRestChecks = 20.0;
    rest_.observe_kinetic_energy(engine.time(), engine.kinetic_energy());
    const long every =
        std::max(1L, static_cast<long>(spec_.rest.window / (kRestChecks * engine.time_step())));
    if (engine.steps() % every == 0) {
      const analysis::CollapseMeasures measures = deposit(engine.particles_as_built());
      rest_.observe_deposit(engine.time(), measures.runout, measures.final_height);
    }
  }
  // Why the free run ended, when, and the criterion it was judged by; the measures of the
  // summary are those of that time.
  void add_stop_keys(const std::vector<const std::vector<double>*>& rows,
                     nlohmann::json& summary) const {
    summary["stop"] = rest_.at_rest() ? "at rest" : "duration";
    if (!rows.empty()) summary["stop_time"] = (*rows.back())[1];
    if (!stops_at_rest()) return;
    const analysis::RestSettings& rest = spec_.rest;
    summary["rest_criterion"] = {{"kinetic_energy_ratio", rest.kinetic_energy_ratio},
                                 {"window", rest.window},
                                 {"deposit_change", rest.deposit_change}};
  }
  void write_snapshot(std::size_t k, const Engine<2>& engine) const {
    write_atomically(directory_ + "/" + snapshot_name(k) + ".csv",
                     snapshot_csv(engine.particles_as_built()));
  }
  std::string profile_script(const std::string& directory) const {
    // The whole container in x (walls and soil), the soil's top with room above it in y; each
    // profile point is the top of a column of cells dx wide, drawn centred (histeps).
    Eigen::AlignedBox2d box = soil_box();
    for (const auto& wall : spec_.domain.walls)
      for (const auto& p : wall.points) box.extend(Eigen::Vector2d(p.x(), box.min().y()));
    const double top = box.max().y();
    std::ostringstream script;
    script << "set datafile separator ','\nset grid\nset key below\n"
           << "set xlabel 'x (m)'\nset ylabel 'y (m)'\n"
           << "set xrange [" << box.min().x() << ":" << box.max().x() << "]\n"
           << "set yrange [" << std::min(0.0, box.min().y()) << ":" << 1.15 * top << "]\n"
           << "set title '" << spec_.scene << ": initial and final free surface, failure surface"
           << (factor_ != 1.0 ? " (F = " + std::to_string(factor_) + ")" : std::string())
           << ", dx = " << spec_.physics.spacing << " m'\n";
    const FrontReference& reference = spec_.front_reference;
    if (reference.high > reference.low) {
      script << "set object 1 rect from " << reference.low << ",0 to " << reference.high << ","
             << 0.04 * top << " fc rgb '#888888' fs solid 0.5 noborder\n"
             << "set label 1 '" << reference.label << "' at " << reference.low << "," << 0.08 * top
             << "\n";
    }
    script << "plot '" << directory << "/initial_profile.csv' using 1:2 with histeps lw 2 dt 2 "
           << "lc rgb 'black' title 'initial free surface', '" << directory
           << "/free_surface_profile.csv' using 1:2 with histeps lw 2 lc rgb '#c0392b' "
           << "title 'final free surface', '" << directory
           << "/failure_surface.csv' using 1:2 with linespoints pt 7 ps 0.6 lc rgb '#2471a3' "
              "title 'failure surface (band centre)'\n";
    return script.str();
  }
  std::string snapshot_script(const std::string& directory, std::size_t k) const {
    const std::string csv = "'" + directory + "/" + snapshot_name(k) + ".csv'";
    // Two panels at the soil's aspect ratio (the plot is about 0.75 of the canvas width).
    const Eigen::AlignedBox2d box = soil_box();
    const double aspect = box.sizes().y() / std::max(box.sizes().x(), 1e-12);
    const int height = std::clamp(static_cast<int>(2.0 * (750.0 * aspect + 130.0)), 500, 1800);
    std::ostringstream script;
    script
        << "set terminal pngcairo size 1000," << height << "\nset datafile separator ','\n"
        << "set multiplot layout 2,1 title '" << spec_.scene << ", t = " << spec_.snapshots[k]
        << " s" << (stages_.size() > 1 ? " of the free run" : "") << "'\n"
        << "set size ratio -1\nset xlabel 'x (m)'\nset ylabel 'y (m)'\nset palette rgb 33,13,10\n"
        << "set key off\nset cblabel 'deviatoric strain (-)'\n"
        << "plot " << csv << " using 1:2:3 with points pt 5 ps 0.5 palette\n"
        << "set cblabel 'displacement (m)'\n"
        << "plot " << csv << " using 1:2:4 with points pt 5 ps 0.5 palette\n"
        << "unset multiplot\n";
    return script.str();
  }

  // The soil's bounding box at the start (regions or points).
  Eigen::AlignedBox2d soil_box() const {
    Eigen::AlignedBox2d box;
    for (const auto& region : spec_.domain.regions)
      for (const auto& p : region.vertices) box.extend(p);
    for (const auto& particle : spec_.domain.points) box.extend(particle.position);
    return box;
  }

  const GeneralSpec& spec_;
  std::vector<std::shared_ptr<const Model>> models_;
  std::vector<Stage> stages_;
  std::string directory_;
  double factor_ = 1.0;
  std::size_t control_ = 0;
  std::size_t next_snapshot_ = 0;
  std::vector<Eigen::Vector2d> carried_, carried_velocity_, carried_displacement_;
  std::vector<double> carried_density_;
  std::vector<MaterialState> carried_state_;
  std::vector<Vector6> carried_strain_;
  std::vector<analysis::BandPoint> band_;
  analysis::CollapseMeasures measures_;
  std::vector<analysis::ProfilePoint> initial_profile_;
  double largest_strain_ = 0.0;
  std::pair<double, double> extent_{0.0, 0.0};  // of the main deposit at t = 0, cell edges
  double largest_displacement_ = 0.0;           // over every row so far
  std::vector<int> selected_;                   // measures written, in history order
  double initial_mass_ = 0.0, final_mass_ = 0.0;
  analysis::RestCriterion rest_;
};

// The model of a trial: c/F, tan(phi)/F and psi_F = min(psi, phi_F) for perfectly plastic
// Mohr-Coulomb; a linear elastic material (bedrock, a structure) has no strength to divide.
std::shared_ptr<const Model> reduced_model(const std::shared_ptr<const Model>& model,
                                           double factor) {
  if (std::string(model->name()) == "linear-elastic") return model;
  const MohrCoulombParameters& base = *model->mohr_coulomb_parameters();
  constexpr double kDegree = kRadiansPerDegree;
  const analysis::ReducedStrength reduced = analysis::reduce_strength(
      base.cohesion_peak, base.friction_peak / kDegree, base.dilation_peak / kDegree, factor);
  MohrCoulombParameters parameters = base;
  parameters.cohesion_peak = parameters.cohesion_residual = reduced.cohesion;
  parameters.friction_peak = parameters.friction_residual = reduced.friction_angle * kDegree;
  parameters.dilation_peak = parameters.dilation_residual = reduced.dilation_angle * kDegree;
  // The input readers admit only "mohr-coulomb" (a MohrCoulomb) and "linear-elastic" here.
  const auto& mohr_coulomb = static_cast<const MohrCoulomb&>(*model);
  return std::make_shared<MohrCoulomb>(parameters, mohr_coulomb.scheme(),
                                       mohr_coulomb.scheme_options());
}

std::vector<std::shared_ptr<const Model>> models_of(const GeneralSpec& spec) {
  std::vector<std::shared_ptr<const Model>> models;
  for (const auto& material : spec.materials) models.push_back(material.model);
  return models;
}

nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  if (!in) return nullptr;
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception&) {
    return nullptr;
  }
}

// One trial of the search in `folder`: reused when a resumed search finds it finished, resumed
// from its checkpoint when it was interrupted. A run stopped by a watchdog (a particle thrown out
// of the domain, NaN) failed.
nlohmann::json run_trial(const GeneralSpec& spec, double factor, const std::string& folder,
                         const RunOptions& options) {
  RunOptions trial = options;
  trial.directory = folder;
  trial.resume.clear();
  std::vector<std::shared_ptr<const Model>> reduced;
  for (const auto& model : models_of(spec)) reduced.push_back(reduced_model(model, factor));
  GeneralScene scene(spec, std::move(reduced), {{spec.trial_duration, true, false}}, folder,
                     factor);
  if (!options.resume.empty()) {
    const nlohmann::json previous = read_json(folder + "/summary.json");
    if (previous.is_object() && previous.value("strength_factor", 0.0) == factor &&
        previous.value("status", "") != "interrupted") {
      return previous;
    }
    if (std::filesystem::exists(folder + "/checkpoint.bin")) trial.resume = folder;
  }
  try {
    return run_loop(scene, trial);
  } catch (const NumericalError&) {
    nlohmann::json summary = read_json(folder + "/summary.json");
    if (!summary.is_object() || summary.value("status", "") == "interrupted") throw;
    summary["verdict"] = "failed";
    return summary;
  }
}

nlohmann::json run_strength_reduction(const GeneralSpec& spec, const RunOptions& options) {
  std::filesystem::create_directories(options.directory);
  nlohmann::json trials = nlohmann::json::array();
  auto fails_at = [&](double factor) {
    char name[32];
    std::snprintf(name, sizeof name, "/trial_%02zu", trials.size() + 1);
    const std::string folder = options.directory + name;
    const nlohmann::json summary = run_trial(spec, factor, folder, options);
    const bool failed = summary.value("verdict", "") != "stable";
    trials.push_back({{"factor", factor},
                      {"folder", std::string(name + 1)},
                      {"verdict", summary.value("verdict", "")},
                      {"status", summary.value("status", "")},
                      {"control_displacement", summary.value("control_displacement", 0.0)},
                      {"evidence", summary.value("evidence", nlohmann::json::object())},
                      {"wall_time", summary.value("wall_time", 0.0)}});
    return failed;
  };
  const analysis::StrengthReductionResult result =
      analysis::find_factor_of_safety(fails_at, spec.search);
  nlohmann::json summary;
  summary["scene"] = spec.scene;
  summary["analysis"] = "strength-reduction";
  summary["status"] = "finished";
  summary["outcome"] = analysis::to_string(result.outcome);
  const bool converged = result.outcome == analysis::StrengthReductionOutcome::converged;
  summary["factor_of_safety"] = converged ? nlohmann::json(result.factor_of_safety()) : nullptr;
  summary["factor_of_safety_bracket"] = {result.stable_factor, result.failed_factor};
  summary["factor_of_safety_uncertainty"] = result.uncertainty();
  summary["spacing"] = spec.physics.spacing;
  summary["trial_duration"] = spec.trial_duration;
  summary["criterion"] = {{"window", spec.criterion.window},
                          {"kinetic_energy_ratio", spec.criterion.kinetic_energy_ratio_threshold},
                          {"growth_ratio", spec.criterion.growth_ratio},
                          {"displacement_floor", spec.criterion.displacement_floor},
                          {"runaway_displacement", spec.criterion.runaway_displacement}};
  summary["trials"] = trials;
  double wall = 0.0;
  for (const auto& trial : trials) wall += trial["wall_time"].get<double>();
  summary["wall_time"] = wall;
  // The failure surface of the failed end of the bracket: the mechanism at the factor of safety.
  for (const auto& trial : trials) {
    if (result.failed_factor > 0.0 && trial["factor"].get<double>() == result.failed_factor) {
      const std::string folder = options.directory + "/" + trial["folder"].get<std::string>();
      std::ifstream band(folder + "/failure_surface.csv");
      std::stringstream text;
      text << band.rdbuf();
      write_atomically(options.directory + "/failure_surface.csv", text.str());
      summary["failure_surface"] = "failure_surface.csv";
      summary["failure_surface_trial"] = trial["folder"];
      break;
    }
  }
  write_atomically(options.directory + "/summary.json", summary.dump(2) + "\n");
  return summary;
}
}  // namespace

nlohmann::json run_general(const GeneralSpec& spec, const RunOptions& options) {
  if (spec.analysis == GeneralAnalysis::strength_reduction) {
    return run_strength_reduction(spec, options);
  }
  const bool gates = std::any_of(spec.domain.walls.begin(), spec.domain.walls.end(),
                                 [](const geometry::WallPolyline& wall) { return wall.removable; });
  std::vector<Stage> stages;
  if (spec.settle_duration > 0.0) stages.push_back({spec.settle_duration, true, gates});
  stages.push_back({spec.duration, false, false});
  GeneralScene scene(spec, models_of(spec), std::move(stages), options.directory, 1.0);
  return run_loop(scene, options);
}

}  // namespace shearband::sph
