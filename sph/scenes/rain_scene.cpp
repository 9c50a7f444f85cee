// The rainfall scenes' common run (rain_scene.hpp): the rain case by the staggered scheme, the
// run-out, their measures, snapshots and figures.
//
// Outputs: history.csv (suction at the surface and at depth, relaxations, displacements, water
// balance), summary.json (failure_time, runout, max_displacement, the suction of the slip zone at
// the start and at failure; suction_snapshots lists the snapshots' times and files),
// suction_NN.csv at the [output] suction_times before a failure and one at it, failure_state.csv
// (the particles at failure and at the end), figures suction_contours.png and
// deviatoric_strain.png.
#include "sph/scenes/rain_scene.hpp"

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <iomanip>
#include <limits>
#include <sstream>

#include "sph/analysis/collapse_measures.hpp"
#include "sph/analysis/geostatic_stress.hpp"
#include "sph/output.hpp"
#include "sph/particle_io.hpp"
#include "sph/run_loop.hpp"
#include "sph/scenes/gravity_scene_support.hpp"
#include "sph/scenes/scene_support.hpp"
#include "sph/terms/confining_boundary.hpp"

namespace shearband::sph {

namespace {
using geometry::Point;

const std::vector<std::string> kColumns = {
    "surface_suction",    "deep_suction", "min_suction",    "relaxations",
    "relaxation_steps",   "unsettled",    "kinetic_energy", "max_displacement",
    "max_x_displacement", "water_volume", "boundary_inflow"};
enum Column {
  kSurface,
  kDeep,
  kMinimum,
  kRelaxations,
  kRelaxationSteps,
  kUnsettled,
  kKinetic,
  kDisplacement,
  kRunout,
  kWater,
  kInflow
};

struct Snapshot {
  double time = 0.0;
  std::vector<double> x, y, value;
};

class RainScene final : public Scene<2> {
 public:
  RainScene(RainSpec spec, RainDomain domain, std::string directory)
      : spec_(std::move(spec)), domain_(std::move(domain)), directory_(std::move(directory)) {}
  std::string name() const override { return domain_.scene; }
  std::string fingerprint() const override {
    std::ostringstream text;
    text << std::setprecision(17) << domain_.scene << " model=" << spec_.model->name()
         << " dx=" << spec_.physics.spacing << " h/dx=" << spec_.physics.smoothing_ratio
         << domain_.description << " s0=" << spec_.initial_suction
         << " s_rain=" << spec_.rain_suction << " rain=" << spec_.rain
         << " T=" << spec_.rain_duration << " T_run=" << spec_.runout_duration
         << " ds=" << spec_.coupling.suction_change
         << " fixed_stress=" << spec_.coupling.fixed_stress_storage
         << spec_.seepage.air_fingerprint(spec_.hydraulic);
    // Only when on, so that a run without it keeps the checkpoints of the runs before the key.
    if (spec_.runout_seepage) text << " runout_seepage=1 runout_step=" << spec_.runout_time_step;
    if (spec_.coupling.water_weight) text << " water_weight=1";
    if (spec_.coupling.porosity_update) text << " porosity_update=1";
    return text.str();
  }
  const Model& model() const override { return *spec_.model; }
  const RunSettings& run_settings() const override { return spec_.run; }
  int cases() const override { return 2; }
  bool numbered_cases() const override { return true; }
  std::size_t estimated_particles() const override { return domain_.estimated_particles; }

  std::unique_ptr<Engine<2>> build(int k) override {
    const double dx = spec_.physics.spacing;
    scenes::DomainParticles built =
        scenes::build_domain(domain_.domain, dx, spec_.physics.smoothing_ratio * dx,
                             spec_.physics.density, spec_.physics.gravity.acceleration, false);
    PhysicsSettings physics = spec_.physics;
    physics.damping.enabled = k == 0;  // the relaxations are damped, the run-out is not
    MaterialTable table(*spec_.model, spec_.physics.density);
    const std::size_t soil = built.particles.soil_count;
    if (k == 0) {
      start_.assign(built.particles.position.begin(), built.particles.position.begin() + soil);
      classify(start_);
      extent_ = analysis::deposit_extent(start_, deposit_frame());
      std::vector<terms::WallHydraulics> walls;
      for (int polyline : built.wall_polyline) walls.push_back(domain_.wall_hydraulics[polyline]);
      auto engine = scenes::make_unsaturated_engine(physics, std::move(table), std::move(built));
      const double air = spec_.seepage.air_pressure;
      auto seepage = std::make_unique<terms::Seepage<2>>(
          spec_.hydraulic, spec_.seepage, std::vector<double>(soil, air - spec_.initial_suction),
          std::move(walls));
      engine->couple_seepage(std::move(seepage), spec_.coupling);
      // The K0 start in equilibrium under the initial suction, then the rain (a resumed run
      // repeats this relaxation before the checkpoint replaces its result).
      engine->relax_to_stage();
      if (spec_.rain) {
        for (std::size_t i : surface_) {
          engine->coupled_seepage()->prescribe(i, air - spec_.rain_suction);
        }
      }
      if (spec_.seepage.flowing_air()) vent_free_surface(*engine->coupled_seepage());
      initial_water_ = engine->seepage()->water_volume();
      if (spec_.runout_seepage) cover(*engine->seepage());
      if (next_snapshot_ == 0 && !spec_.suction_times.empty() && spec_.suction_times[0] == 0.0) {
        snapshots_.push_back(take(*engine, 0.0, suction_of(*engine)));
        next_snapshot_ = 1;
      }
      return engine;
    }
    auto& particles = built.particles;
    for (std::size_t i = 0; i < soil; ++i) {
      particles.position[i] = carried_.position[i];
      particles.velocity[i] = carried_.velocity[i];
      particles.displacement[i] = carried_.displacement[i];
      particles.mass[i] = carried_.mass[i];  // with the water's weight, the failure's
      particles.density[i] = carried_.density[i];
      particles.state[i] = carried_.state[i];
      particles.strain[i] = carried_.strain[i];
    }
    std::unique_ptr<terms::Seepage<2>> stage;
    if (spec_.runout_seepage) stage = carried_stage(soil, built.wall_polyline);
    auto engine = scenes::make_unsaturated_engine(physics, std::move(table), std::move(built));
    engine->set_pore_fluid_pressure(carried_pressure_);
    engine->set_suction(carried_suction_);
    if (stage) {
      engine->seep_during_dynamics(
          std::move(stage), runout_hydraulic_maximum(),
          [this](terms::Seepage<2>& stage) { rain_on_open_surface(stage); }, spec_.coupling);
    }
    return engine;
  }
  double duration(int k) const override {
    return k == 0 ? spec_.rain_duration : spec_.runout_duration;
  }
  std::vector<std::string> columns() const override {
    std::vector<std::string> names = kColumns;
    if (domain_.front_column) names.push_back("front_depth");
    for (const auto& point : domain_.measuring_points) names.push_back("suction_" + point.first);
    return names;
  }

  void measure(int, const Engine<2>& engine, double* out) override {
    const std::vector<double> s = suction_of(engine);
    out[kSurface] = mean_over(s, surface_);
    out[kDeep] = mean_over(s, deep_);
    out[kMinimum] = s.empty() ? 0.0 : *std::min_element(s.begin(), s.end());
    const auto& record = engine.relaxation();
    out[kRelaxations] = double(record.relaxations);
    out[kRelaxationSteps] = double(record.steps);
    out[kUnsettled] = double(record.unsettled);
    out[kKinetic] = engine.kinetic_energy();
    const auto& particles = engine.particles();
    double largest = 0.0, furthest = 0.0;
    for (std::size_t i = 0; i < particles.soil_count; ++i) {
      largest = std::max(largest, particles.displacement[i].norm());
      furthest = std::max(furthest, particles.displacement[i].x());
    }
    out[kDisplacement] = largest;
    out[kRunout] = furthest;
    const auto* seepage = engine.seepage();
    out[kWater] = seepage ? seepage->water_volume() : last_water_;
    out[kInflow] = seepage ? seepage->boundary_inflow() : last_inflow_;
    std::size_t column = kColumns.size();
    if (domain_.front_column) {
      if (seepage) last_front_ = front_depth(seepage->saturation());
      out[column++] = last_front_;
    }
    for (std::size_t i : sensors_) out[column++] = s.empty() ? 0.0 : s[i];
  }

  void after_step(int k, const Engine<2>& engine) override {
    if (k != 0 || failure_time_ >= 0.0) return;
    while (next_snapshot_ < spec_.suction_times.size() &&
           engine.time() >= spec_.suction_times[next_snapshot_] - 0.5 * engine.time_step()) {
      snapshots_.push_back(take(engine, engine.time(), suction_of(engine)));
      ++next_snapshot_;
    }
    const auto& record = engine.relaxation();
    if (record.unsettled > 0) {
      failure_time_ = record.first_unsettled_time;
      failure_suction_ = suction_of(engine);
      failure_ = take(engine, failure_time_, deviatoric_strains(engine));
      // From here the rain case holds the state at failure to its end (the run-out is the next
      // case), so the last suction snapshot is the failure's, at its own time: later requested
      // times would only repeat it under a later label.
      snapshots_.push_back(take(engine, failure_time_, failure_suction_));
    }
  }

  void finish_case(int k, const Engine<2>& engine) override {
    const auto& particles = engine.particles();
    const std::size_t soil = particles.soil_count;
    if (k == 0) {
      carried_ = particles;
      carried_pressure_ = engine.pore_fluid_pressure();
      carried_suction_ = engine.suction();
      if (carried_pressure_.empty()) carried_pressure_.assign(soil, 0.0);
      if (carried_suction_.empty()) carried_suction_.assign(soil, 0.0);
      last_water_ = engine.seepage()->water_volume();
      last_inflow_ = engine.seepage()->boundary_inflow();
      hydraulic_step_ = engine.time_step();
      hydraulic_substeps_ = engine.seepage()->substeps();
      mechanical_step_ = engine.mechanical_time_step();
      if (spec_.seepage.flowing_air()) {
        air_content_end_ = engine.seepage()->air_content();
        air_inflow_ = engine.seepage()->air_inflow();
        air_iterations_ = engine.seepage()->air_iterations();
      }
      relaxations_ = engine.relaxation().relaxations;
      relaxation_steps_ = engine.relaxation().steps;
      if (spec_.runout_seepage) {
        std::ostringstream stage(std::ios::binary);
        engine.seepage()->save(stage);
        carried_stage_ = stage.str();
      }
      return;
    }
    end_suction_ = suction_of(engine);
    runout_hydraulic_steps_ = engine.dynamic_hydraulic_steps();
    if (engine.seepage()) {
      runout_hydraulic_substeps_ = engine.seepage()->substeps() - hydraulic_substeps_;
    }
    final_ = take(engine, engine.time(), deviatoric_strains(engine));
    double largest = 0.0, furthest = 0.0;
    for (std::size_t i = 0; i < soil; ++i) {
      largest = std::max(largest, particles.displacement[i].norm());
      furthest = std::max(furthest, particles.displacement[i].x());
    }
    max_displacement_ = largest;
    largest_x_displacement_ = furthest;
    toe_advance_ = analysis::measure_spreading(scenes::soil_positions(particles), extent_.first,
                                               extent_.second, deposit_frame())
                       .runout;
    runout_ = domain_.runout == RunoutMeasure::toe_advance ? toe_advance_ : furthest;
    write_data_files();
  }

  nlohmann::json summary(LoopResult&) override {
    nlohmann::json summary = domain_.summary_keys;
    summary["rain"] = spec_.rain;
    summary["initial_suction"] = spec_.initial_suction;
    summary["rain_suction"] = spec_.rain_suction;
    summary["rain_duration"] = spec_.rain_duration;
    summary["runout_duration"] = spec_.runout_duration;
    summary["failed"] = failure_time_ >= 0.0;
    summary["failure_time"] =
        failure_time_ >= 0.0 ? nlohmann::json(failure_time_) : nlohmann::json();
    nlohmann::json snapshots = nlohmann::json::array();
    for (std::size_t k = 0; k < snapshots_.size(); ++k) {
      snapshots.push_back({{"time", snapshots_[k].time}, {"file", snapshot_file(k)}});
    }
    summary["suction_snapshots"] = snapshots;
    summary["runout"] = runout_;
    summary["runout_measure"] =
        domain_.runout == RunoutMeasure::toe_advance ? "toe_advance" : "largest_x_displacement";
    summary["toe_advance"] = toe_advance_;
    summary["max_x_displacement"] = largest_x_displacement_;
    summary["max_displacement"] = max_displacement_;
    summary["hydraulic_time_step"] = hydraulic_step_;
    summary["hydraulic_substeps"] = hydraulic_substeps_;
    summary["mechanical_time_step"] = mechanical_step_;
    summary["relaxations"] = relaxations_;
    summary["relaxation_steps"] = relaxation_steps_;
    // The slip zone: particles whose final deviatoric strain is at least half the largest.
    const std::vector<std::size_t> band = slip_zone();
    summary["slip_zone_particles"] = band.size();
    summary["slip_zone_initial_suction"] = spec_.initial_suction;
    summary["slip_zone_suction_at_failure"] =
        failure_time_ >= 0.0 && !band.empty() ? nlohmann::json(mean_over(failure_suction_, band))
                                              : nlohmann::json();
    summary["deep_suction_at_failure"] = failure_time_ >= 0.0 && !deep_.empty()
                                             ? nlohmann::json(mean_over(failure_suction_, deep_))
                                             : nlohmann::json();
    summary["max_deviatoric_strain"] =
        final_.value.empty() ? 0.0 : *std::max_element(final_.value.begin(), final_.value.end());
    if (domain_.front_column) {  // the infiltration scenes' measures, and their water balance
      summary["front_saturation"] = domain_.front_saturation;
      summary["front_depth"] = last_front_;
      summary["water_volume_initial"] = initial_water_;
      summary["water_volume_end"] = last_water_;
      summary["boundary_inflow"] = last_inflow_;
    }
    if (spec_.seepage.flowing_air()) {  // the rain case's air; absent with atmospheric air
      summary["air_content_initial"] = initial_air_;
      summary["air_content_end"] = air_content_end_;
      summary["air_inflow"] = air_inflow_;
      summary["air_iterations"] = air_iterations_;
    }
    if (spec_.runout_seepage) {  // only then, so that a run without it writes what it wrote
      summary["seepage_during_runout"] = true;
      summary["runout_hydraulic_steps"] = runout_hydraulic_steps_;
      summary["runout_hydraulic_substeps"] = runout_hydraulic_substeps_;
      summary["deep_suction_at_end"] =
          deep_.empty() ? nlohmann::json() : nlohmann::json(mean_over(end_suction_, deep_));
      summary["slip_zone_suction_at_end"] =
          band.empty() ? nlohmann::json() : nlohmann::json(mean_over(end_suction_, band));
    }
    return summary;
  }

  // The Bishop pressure of every frame, and the suction where no seepage stage writes it (the
  // run-out case, whose suctions are frozen).
  std::vector<vtp::Array> frame_fields(const Engine<2>& engine) override {
    std::vector<vtp::Array> arrays;
    if (!engine.pore_fluid_pressure().empty()) {
      arrays.push_back({"pore_fluid_pressure", 1, engine.pore_fluid_pressure(), {}});
    }
    if (!engine.seepage() && !engine.suction().empty()) {
      arrays.push_back({"suction", 1, engine.suction(), {}});
    }
    return arrays;
  }

  nlohmann::json write_outputs(const LoopResult&, const std::string& directory) override {
    nlohmann::json figures = nlohmann::json::array();
    if (!snapshots_.empty() &&
        run_gnuplot(suction_script(directory), directory + "/suction_contours.png")) {
      figures.push_back("suction_contours.png");
    }
    if (!final_.value.empty() &&
        run_gnuplot(strain_script(directory), directory + "/deviatoric_strain.png")) {
      figures.push_back("deviatoric_strain.png");
    }
    return figures;
  }

  void save(std::ostream& out) const override { binary::save_fields(out, *this); }
  void restore(std::istream& in) override { binary::restore_fields(in, *this); }
  // The checkpoint's fields, one list for both directions (binary_io.hpp).
  template <class Self, class Archive>
  static void fields(Self& self, Archive& archive) {
    archive(self.next_snapshot_);
    archive(self.failure_time_);
    archive.sequence(self.snapshots_, [](auto& a, auto& s) { snapshot_fields(s, a); });
    snapshot_fields(self.failure_, archive);
    archive(self.failure_suction_);
    binary::particle_fields(self.carried_, archive);
    archive(self.carried_pressure_);
    archive(self.carried_suction_);
    // What the rain case left for the run-out's rows and the summary: a run resumed in the
    // run-out does not build the rain case again.
    archive(self.surface_);
    archive(self.deep_);
    archive(self.initial_water_);
    archive(self.last_water_);
    archive(self.last_inflow_);
    archive(self.hydraulic_step_);
    archive(self.mechanical_step_);
    archive(self.relaxations_);
    archive(self.relaxation_steps_);
    archive(self.hydraulic_substeps_);
    archive(self.extent_.first);
    archive(self.extent_.second);
    // Only for the scenes that have them, so that the others keep their checkpoints.
    if (self.domain_.front_column || !self.domain_.measuring_points.empty()) {
      archive(self.front_);
      archive(self.front_depths_);
      archive(self.last_front_);
      archive(self.sensors_);
    }
    if (self.spec_.seepage.flowing_air()) {  // so does the air
      archive(self.initial_air_);
      archive(self.air_content_end_);
      archive(self.air_inflow_);
      archive(self.air_iterations_);
    }
    if (self.spec_.runout_seepage) {  // the fingerprint tells a reader whether these follow
      archive(self.carried_stage_);
      archive(self.covered_);
      archive(self.end_suction_);
      archive(self.runout_hydraulic_steps_);
      archive(self.runout_hydraulic_substeps_);
    }
  }

 private:
  template <class SnapshotType, class Archive>
  static void snapshot_fields(SnapshotType& snapshot, Archive& archive) {
    archive(snapshot.time);
    archive(snapshot.x);
    archive(snapshot.y);
    archive(snapshot.value);
  }

  // Surface particles: the row nearest the rained surface (§6.4.3: the rain is a pressure held
  // on the particles nearest the open surface); deep ones: the scene's measuring zone.
  void classify(const std::vector<Point>& start) {
    const double dx = spec_.physics.spacing;
    surface_.clear();
    deep_.clear();
    for (std::size_t i = 0; i < start.size(); ++i) {
      if (domain_.rain_depth(start[i]) < dx) surface_.push_back(i);
      if (domain_.deep(start[i])) deep_.push_back(i);
    }
    front_.clear();
    front_depths_.clear();
    if (domain_.front_column) {
      for (std::size_t i = 0; i < start.size(); ++i) {
        if (domain_.front_column(start[i])) front_.push_back(i);
      }
      std::sort(front_.begin(), front_.end(), [&](std::size_t a, std::size_t b) {
        return domain_.rain_depth(start[a]) < domain_.rain_depth(start[b]);
      });
      for (std::size_t i : front_) front_depths_.push_back(domain_.rain_depth(start[i]));
    }
    sensors_.clear();
    for (const auto& point : domain_.measuring_points) {
      std::size_t nearest = 0;
      for (std::size_t i = 1; i < start.size(); ++i) {
        if ((start[i] - point.second).norm() < (start[nearest] - point.second).norm()) nearest = i;
      }
      sensors_.push_back(nearest);
    }
  }
  double front_depth(const std::vector<double>& saturation) const {
    const double threshold = domain_.front_saturation;
    if (front_.empty() || saturation[front_[0]] < threshold) return 0.0;
    for (std::size_t k = 0; k + 1 < front_.size(); ++k) {
      const double above = saturation[front_[k]], below = saturation[front_[k + 1]];
      if (below < threshold) {
        const double share = (above - threshold) / (above - below);
        return front_depths_[k] + share * (front_depths_[k + 1] - front_depths_[k]);
      }
    }
    return front_depths_.back();
  }
  // The particles on the start's free surface (the stage's f_i of Eq 4.11 at the detector's
  // threshold) that take no rain: the covered crest of the Masa-sand slope. The run-out rains on
  // every other free surface it opens.
  void cover(const terms::Seepage<2>& stage) {
    const std::vector<double>& index = stage.surface_index();
    const double threshold = terms::ConfiningBoundaryParameters::thesis_threshold(2);
    covered_.assign(index.size(), 0);
    for (std::size_t i = 0; i < index.size(); ++i) covered_[i] = index[i] <= threshold;
    for (std::size_t i : surface_) covered_[i] = 0;
  }
  // Flowing air leaves through every face open to the atmosphere, rained or not (a cover keeps
  // the rain out, not the air): the start's free surface, by the detector's threshold as in
  // cover(). These vents go with their particles through the run-out.
  void vent_free_surface(terms::Seepage<2>& stage) {
    const std::vector<double>& index = stage.surface_index();
    const double threshold = terms::ConfiningBoundaryParameters::thesis_threshold(2);
    for (std::size_t i = 0; i < index.size(); ++i) {
      if (index[i] <= threshold) stage.vent(i);
    }
    initial_air_ = stage.air_content();
  }
  // The rain during the run-out: the rained surface of the start wherever it has gone, and every
  // particle now on a free surface that faces up (outward direction with a component along +y)
  // and was not on the start's covered surface.
  void rain_on_open_surface(terms::Seepage<2>& stage) const {
    if (!spec_.rain) return;
    const std::vector<double>& index = stage.surface_index();
    const double threshold = terms::ConfiningBoundaryParameters::thesis_threshold(2);
    std::vector<unsigned char> rained(index.size(), 0);
    for (std::size_t i : surface_) rained[i] = 1;
    std::vector<std::size_t> held = surface_;
    for (std::size_t i = 0; i < index.size(); ++i) {
      if (!rained[i] && !covered_[i] && index[i] <= threshold && stage.outward()[i].y() > 0.0) {
        held.push_back(i);
      }
    }
    stage.hold_only(held, spec_.seepage.air_pressure - spec_.rain_suction);
  }
  // The longest hydraulic step of the run-out: runout_time_step, and [hydraulics] time_step.
  double runout_hydraulic_maximum() const {
    const double cap = spec_.coupling.time_step;
    return cap > 0.0 ? std::min(cap, spec_.runout_time_step) : spec_.runout_time_step;
  }
  // The rain case's stage at its end, for the run-out to carry on.
  std::unique_ptr<terms::Seepage<2>> carried_stage(std::size_t soil,
                                                   const std::vector<int>& wall_polyline) const {
    std::vector<terms::WallHydraulics> walls;
    for (int polyline : wall_polyline) walls.push_back(domain_.wall_hydraulics[polyline]);
    auto stage = std::make_unique<terms::Seepage<2>>(spec_.hydraulic, spec_.seepage,
                                                     std::vector<double>(soil, 0.0), walls);
    std::istringstream in(carried_stage_, std::ios::binary);
    stage->restore(in);
    return stage;
  }
  // The floor is y = 0 (the toe's ground of both scenes); the front is measured along +x.
  analysis::DepositFrame deposit_frame() const {
    analysis::DepositFrame frame;
    frame.spacing = spec_.physics.spacing;
    return frame;
  }
  std::vector<double> suction_of(const Engine<2>& engine) const {
    if (const auto* seepage = engine.seepage()) {
      std::vector<double> s(seepage->pressure().size());
      for (std::size_t i = 0; i < s.size(); ++i) s[i] = seepage->suction(i);
      return s;
    }
    return engine.suction();
  }
  static double mean_over(const std::vector<double>& values, const std::vector<std::size_t>& at) {
    if (at.empty() || values.empty()) return 0.0;
    double sum = 0.0;
    for (std::size_t i : at) sum += values[i];
    return sum / double(at.size());
  }
  static std::vector<double> deviatoric_strains(const Engine<2>& engine) {
    const auto& particles = engine.particles();
    std::vector<double> strain(particles.soil_count);
    for (std::size_t i = 0; i < strain.size(); ++i) {
      strain[i] = deviatoric_strain(particles.strain[i]);
    }
    return strain;
  }
  static Snapshot take(const Engine<2>& engine, double time, std::vector<double> values) {
    const auto& particles = engine.particles();
    Snapshot s;
    s.time = time;
    for (std::size_t i = 0; i < particles.soil_count; ++i) {
      s.x.push_back(particles.position[i].x());
      s.y.push_back(particles.position[i].y());
    }
    s.value = std::move(values);
    return s;
  }
  std::vector<std::size_t> slip_zone() const {
    std::vector<std::size_t> band;
    if (final_.value.empty()) return band;
    const double largest = *std::max_element(final_.value.begin(), final_.value.end());
    if (!(largest > 0.0)) return band;
    for (std::size_t i = 0; i < final_.value.size(); ++i) {
      if (final_.value[i] >= 0.5 * largest) band.push_back(i);
    }
    return band;
  }

  static std::string snapshot_file(std::size_t k) {
    char name[64];
    std::snprintf(name, sizeof name, "suction_%02zu.csv", k + 1);
    return name;
  }
  static std::string snapshot_csv(const Snapshot& s, const char* name) {
    std::ostringstream text;
    text << std::setprecision(10) << "x,y," << name << "\n";
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      text << s.x[i] << ',' << s.y[i] << ',' << s.value[i] << '\n';
    }
    return text.str();
  }
  void write_data_files() const {
    for (std::size_t k = 0; k < snapshots_.size(); ++k) {
      write_atomically(directory_ + "/" + snapshot_file(k), snapshot_csv(snapshots_[k], "suction"));
    }
    if (!failure_.value.empty()) {
      write_atomically(directory_ + "/failure_state.csv",
                       snapshot_csv(failure_, "deviatoric_strain"));
    }
    write_atomically(directory_ + "/final_state.csv", snapshot_csv(final_, "deviatoric_strain"));
  }

  std::string frame_geometry() const {
    const Eigen::AlignedBox2d& box = domain_.figure_box;
    std::ostringstream text;
    text << "set size ratio -1\nset xrange [" << box.min().x() << ":" << box.max().x()
         << "]\nset yrange [" << box.min().y() << ":" << box.max().y() << "]\n"
         << "set xlabel 'x (m)'\nset ylabel 'y (m)'\n";
    return text.str();
  }
  std::string suction_script(const std::string& directory) const {
    std::ostringstream script;
    const std::size_t panels = snapshots_.size();
    const std::size_t columns = panels > 2 ? 2 : 1, rows = (panels + columns - 1) / columns;
    script << "set datafile separator ','\n"
           << "set terminal pngcairo size " << 800 * columns << "," << 340 * rows + 60
           << " noenhanced\n"
           << "set multiplot layout " << rows << "," << columns << " title '" << domain_.title
           << ": "
           << "suction s = p_a - p_l (kPa), rain at s = " << spec_.rain_suction / 1e3
           << " kPa on the open surface'\n"
           << frame_geometry() << "set palette rgb 33,13,10\nset cbrange [0:"
           << std::max(spec_.initial_suction, spec_.rain_suction) / 1e3 << "]\n"
           << "set cblabel 'suction (kPa)'\n";
    for (std::size_t k = 0; k < panels; ++k) {
      const bool at_failure = failure_time_ >= 0.0 && k + 1 == panels;
      script << "set title sprintf('t = %.4g h" << (at_failure ? ", failure" : "") << "', "
             << snapshots_[k].time / 3600.0 << ")\n"
             << "plot '" << directory << '/' << snapshot_file(k)
             << "' skip 1 using 1:2:($3/1e3) with points pt 5 ps 0.5 lc palette notitle\n";
    }
    script << "unset multiplot\n";
    return script.str();
  }
  std::string strain_script(const std::string& directory) const {
    std::ostringstream script;
    const bool failed = !failure_.value.empty();
    double largest = 0.0;
    for (double v : final_.value) largest = std::max(largest, v);
    script << "set datafile separator ','\n"
           << "set terminal pngcairo size 900," << (failed ? 700 : 360) << " noenhanced\n"
           << "set multiplot layout " << (failed ? 2 : 1) << ",1 title '" << domain_.title
           << ": deviatoric strain (thesis 4.4.1)'\n"
           << frame_geometry()
           << "set palette rgb 33,13,10\nset cbrange [0:" << std::max(largest, 1e-6)
           << "]\nset cblabel 'deviatoric strain (-)'\n";
    if (failed) {
      script << "set title sprintf('at failure, t = %.4g h', " << failure_.time / 3600.0 << ")\n"
             << "plot '" << directory
             << "/failure_state.csv' skip 1 using 1:2:3 with points pt 5 ps 0.5 lc palette "
                "notitle\n";
    }
    script << "set title sprintf('end of the run-out, %.3g s after "
           << (failed ? "failure" : "the rain") << "', " << spec_.runout_duration << ")\n"
           << "plot '" << directory
           << "/final_state.csv' skip 1 using 1:2:3 with points pt 5 ps 0.5 lc palette notitle\n"
           << "unset multiplot\n";
    return script.str();
  }

  RainSpec spec_;
  RainDomain domain_;
  std::string directory_;
  std::vector<Point> start_;
  std::vector<std::size_t> surface_, deep_;
  std::vector<std::size_t> front_, sensors_;  // the front's line by depth; the sensors
  std::vector<double> front_depths_;
  double last_front_ = 0.0;
  double initial_water_ = 0.0, last_water_ = 0.0, last_inflow_ = 0.0;
  double initial_air_ = 0.0, air_content_end_ = 0.0, air_inflow_ = 0.0;
  long air_iterations_ = 0;
  double hydraulic_step_ = 0.0, mechanical_step_ = 0.0;
  long relaxations_ = 0, relaxation_steps_ = 0, hydraulic_substeps_ = 0;
  std::size_t next_snapshot_ = 0;
  std::vector<Snapshot> snapshots_;
  double failure_time_ = -1.0;
  std::vector<double> failure_suction_;
  Snapshot failure_, final_;
  double runout_ = 0.0, max_displacement_ = 0.0;
  double largest_x_displacement_ = 0.0, toe_advance_ = 0.0;
  std::pair<double, double> extent_{0.0, 0.0};  // of the deposit at t = 0, cell edges
  Particles<2> carried_;
  std::vector<double> carried_pressure_, carried_suction_;
  // Seepage during the run-out: the rain case's stage (its checkpoint bytes), the covered part
  // of the start's surface, the suction at the end and the run-out's hydraulic steps.
  std::string carried_stage_;
  std::vector<unsigned char> covered_;
  std::vector<double> end_suction_;
  long runout_hydraulic_steps_ = 0, runout_hydraulic_substeps_ = 0;
};
}  // namespace

RainSpec read_rain_spec(Config& config, const std::string& type) {
  RainSpec spec;
  SceneHead head = read_scene_head(config, type, 2, 2);
  spec.model = std::move(head.model);
  const Model* model = spec.model.get();
  spec.physics = head.physics;
  if (!spec.physics.gravity.enabled) {
    config.section("sph").fail("gravity",
                               "rain on a slope needs gravity: expected true, found false");
  }
  if (spec.physics.integrator != Integrator::leap_frog) {
    config.section("sph").fail("integrator",
                               "the staggered scheme relaxes with leap-frog steps: expected "
                               "\"leap-frog\", found \"rk4\"");
  }

  ConfigSection hydraulics = config.section_or_empty("hydraulics");
  ConfigSection sph = config.section("sph");
  spec.seepage = terms::SeepageParameters::read(hydraulics, sph, spec.physics.gravity);
  ConfigSection material = config.section("material");
  spec.hydraulic = terms::HydraulicMaterial::read(material, spec.seepage.flowing_air());
  spec.coupling = terms::CouplingParameters::read(hydraulics);
  spec.runout_seepage = hydraulics.boolean_or("seepage_during_runout", spec.runout_seepage);
  if (spec.coupling.fixed_stress_storage) {
    spec.hydraulic.skeleton_compressibility = 1.0 / model->elastic().bulk;
  } else if (spec.coupling.porosity_update) {  // the handover needs the fixed-stress storage
    if (hydraulics.has("porosity_update")) {
      hydraulics.fail("porosity_update",
                      "the volume handover needs the fixed-stress storage: expected false with "
                      "fixed_stress_storage = false, found true");
    }
    spec.coupling.porosity_update = false;
  }

  ConfigSection loading = config.section_or_empty("loading");
  spec.earth_pressure_coefficient =
      loading.number_or("earth_pressure_coefficient",
                        analysis::elastic_earth_pressure_coefficient(model->elastic().poisson()),
                        Range::non_negative());
  spec.initial_suction =
      loading.number_or("initial_suction", spec.initial_suction, Range::non_negative());
  spec.rain_suction = loading.number_or("rain_suction", spec.rain_suction, Range::non_negative());
  spec.rain = loading.boolean_or("rain", spec.rain);
  spec.rain_duration = loading.number_or("duration", spec.rain_duration, Range::positive());
  spec.runout_duration =
      loading.number_or("runout_duration", spec.runout_duration, Range::non_negative());
  spec.runout_time_step =
      hydraulics.number_or("runout_time_step", spec.runout_duration / 100.0, Range::positive());
  if (hydraulics.has("runout_time_step") && !spec.runout_seepage) {
    hydraulics.fail("runout_time_step",
                    "the run-out's hydraulic step needs seepage_during_runout: expected it "
                    "with seepage_during_runout = true, found seepage_during_runout = false");
  }
  ConfigSection output = config.section_or_empty("output");
  if (output.has("suction_times")) {
    spec.suction_times = output.numbers("suction_times", Range::non_negative());
    if (!std::is_sorted(spec.suction_times.begin(), spec.suction_times.end()) ||
        spec.suction_times.back() > spec.rain_duration) {
      output.fail("suction_times", "expected increasing times within [loading] duration");
    }
  } else {
    for (int k = 0; k <= 4; ++k) spec.suction_times.push_back(spec.rain_duration * k / 4.0);
  }
  spec.run = RunSettings::read(config);
  return spec;
}

nlohmann::json run_rain_scene(RainSpec spec, RainDomain domain, const RunOptions& options) {
  domain.domain.initial_stress = scenes::InitialStress::k0;
  domain.domain.earth_pressure_coefficient = spec.earth_pressure_coefficient;
  RainScene scene(std::move(spec), std::move(domain), options.directory);
  return run_loop(scene, options);
}

}  // namespace shearband::sph
