// The `infiltration-column` scene (thesis §6.4.1, Table 6.1, Fig 6.5; issue 19): water soaks
// into an unsaturated soil column [0, width] x [0, height] from its drained top, where the
// suction is held at [loading] top_suction, through impermeable sides and bottom, from a uniform
// initial suction. Seepage only (terms/seepage.hpp: the skeleton is held, each step is one
// hydraulic step at its own stability limit). With the linear retention curve of Eq 6.77 and a
// constant permeability the suction obeys the linear diffusion of Eq 6.78 with c_i of Eq 6.79,
// whose closed form is Terzaghi's series (Eq 6.81, verification/pointwise/
// consolidation_series.hpp); the scene compares every soil particle with it.
//
// Outputs: history.csv (time factor, the largest suction error over the particles, the water
// balance, suction and series at three depths), profiles.csv (the suction of every lattice row
// when T_v passes each of [loading] profile_time_factors, with the series), the figure
// suction_profiles.png, and summary.json's max_suction_error: the largest error over the
// history rows from the first profile time on, in units of the suction range.
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>

#include "sph/binary_io.hpp"
#include "sph/output.hpp"
#include "sph/run_loop.hpp"
#include "sph/scenes/scene_support.hpp"
#include "sph/scenes/soil_domain.hpp"
#include "verification/pointwise/consolidation_series.hpp"

namespace shearband::sph {

namespace {
using geometry::Point;

struct ColumnSpec {
  PhysicsSettings physics;
  RunSettings run;
  terms::HydraulicMaterial material;
  terms::SeepageParameters seepage;
  double height = 1.0, width = 0.0;
  double initial_suction = 500.0e3, top_suction = 0.0;
  double end_time_factor = 1.5;
  std::vector<double> profile_time_factors;
  double coefficient = 0.0;  // c_i of Eq 6.79
  double range() const { return initial_suction - top_suction; }
  double duration() const { return end_time_factor * height * height / coefficient; }
  double time_factor(double time) const { return coefficient * time / (height * height); }
  // Eq 6.81 in suction: s = s_top + (s_0 - s_top) p/p0 at depth z below the top.
  double series_suction(double depth, double time) const {
    return top_suction + range() * consolidation_pressure_ratio(depth / height, time_factor(time));
  }
};

const std::vector<std::string> kColumns = {"time_factor",     "suction_error", "water_volume",
                                           "boundary_inflow", "water_balance", "suction_quarter",
                                           "series_quarter",  "suction_half",  "series_half",
                                           "suction_bottom",  "series_bottom"};
enum Column {
  kTimeFactor,
  kError,
  kWater,
  kInflow,
  kBalance,
  kQuarter,
  kSeriesQuarter,
  kHalf,
  kSeriesHalf,
  kBottom,
  kSeriesBottom
};

ColumnSpec read_spec(Config& config, std::unique_ptr<Model>& model) {
  ColumnSpec spec;
  SceneHead head = read_scene_head(config, "infiltration-column", 2, 2);
  model = std::move(head.model);
  spec.physics = head.physics;
  // Eq 6.78 has no gravity term: with the elevation head the column would drain towards a
  // hydrostatic suction profile instead of the series' uniform one.
  refuse_gravity(config, spec.physics, "infiltration-column (Eq 6.78 has no gravity term)");
  ConfigSection hydraulics = config.section_or_empty("hydraulics");
  ConfigSection sph = config.section("sph");
  spec.seepage = terms::SeepageParameters::read(hydraulics, sph, spec.physics.gravity);
  ConfigSection material = config.section("material");
  spec.material = terms::HydraulicMaterial::read(material, spec.seepage.flowing_air());
  if (spec.material.retention.law != RetentionCurve::Law::linear) {
    material.fail("retention_law",
                  "the series of Eq 6.81 holds for the linear curve of Eq 6.77: expected "
                  "'linear'");
  }
  if (spec.material.permeability.law != Permeability::Law::constant) {
    material.fail("permeability_law",
                  "the series of Eq 6.81 holds for a constant permeability (Eq 6.79): expected "
                  "'constant'");
  }
  ConfigSection geometry = config.section_or_empty("geometry");
  const double dx = spec.physics.spacing;
  spec.height = geometry.number_or("height", spec.height, Range::positive());
  spec.width = geometry.number_or("width", 6.0 * dx, Range::positive());
  require_kernel_room(geometry, "height", spec.height, spec.physics);
  require_kernel_room(geometry, "width", spec.width, spec.physics);

  ConfigSection loading = config.section_or_empty("loading");
  const double dry = 1.0 / spec.material.retention.linear.slope;  // S_r = 0 on Eq 6.77
  const Range linear_range = Range::closed(0.0, dry);
  spec.initial_suction = loading.number_or("initial_suction", spec.initial_suction, linear_range);
  spec.top_suction = loading.number_or("top_suction", spec.top_suction, linear_range);
  if (spec.initial_suction == spec.top_suction) {
    loading.fail("top_suction", "expected a suction other than initial_suction, found the same");
  }
  spec.end_time_factor = loading.number_or("time_factor", spec.end_time_factor, Range::positive());
  spec.profile_time_factors =
      loading.has("profile_time_factors")
          ? loading.numbers("profile_time_factors", Range::positive())
          : std::vector<double>{0.01, 0.05, 0.1, 0.2, 0.3, 0.5, 0.7, 1.0, 1.5};
  std::sort(spec.profile_time_factors.begin(), spec.profile_time_factors.end());
  if (spec.profile_time_factors.back() > spec.end_time_factor) {
    std::ostringstream message;
    message << "expected time factors up to [loading] time_factor = " << spec.end_time_factor
            << ", found " << spec.profile_time_factors.back();
    loading.fail("profile_time_factors", message.str());
  }
  spec.coefficient = infiltration_coefficient(
      spec.material.permeability.liquid, spec.material.porosity,
      spec.material.liquid_density * spec.seepage.gravity, spec.material.retention.linear.slope);
  spec.run = RunSettings::read(config);
  config.reject_unknown();
  return spec;
}

std::string fingerprint(const ColumnSpec& spec, const Model& model) {
  std::ostringstream text;
  text << std::setprecision(17) << "infiltration-column model=" << model.name()
       << " dx=" << spec.physics.spacing << " h/dx=" << spec.physics.smoothing_ratio
       << " kernel=" << static_cast<int>(spec.physics.kernel) << " height=" << spec.height
       << " width=" << spec.width << " n=" << spec.material.porosity
       << " a_s=" << spec.material.retention.linear.slope
       << " kappa=" << spec.material.permeability.liquid
       << " K_l=" << spec.material.liquid_bulk_modulus << " rho_l=" << spec.material.liquid_density
       << " g=" << spec.seepage.gravity << " p_a=" << spec.seepage.air_pressure
       << " factor=" << spec.seepage.stability_factor << " s0=" << spec.initial_suction
       << " s_top=" << spec.top_suction << " T=" << spec.end_time_factor
       << spec.seepage.air_fingerprint(spec.material);
  return text.str();
}

// One lattice row of the column at a recorded time: depth of the row, mean SPH suction, series.
struct ProfilePoint {
  double target = 0.0, time_factor = 0.0, depth = 0.0, suction = 0.0, series = 0.0;
};

class InfiltrationColumnScene final : public Scene<2> {
 public:
  InfiltrationColumnScene(Config& config, std::string directory)
      : spec_(read_spec(config, model_)), directory_(std::move(directory)) {}
  std::string name() const override { return "infiltration-column"; }
  std::string fingerprint() const override { return sph::fingerprint(spec_, *model_); }
  const Model& model() const override { return *model_; }
  const RunSettings& run_settings() const override { return spec_.run; }
  std::size_t estimated_particles() const override {
    const double dx = spec_.physics.spacing,
                 layers = std::ceil(2.0 * spec_.physics.smoothing_ratio);
    const double soil = std::round(spec_.width / dx) * std::round(spec_.height / dx);
    return static_cast<std::size_t>(soil + 2.0 * layers * (spec_.height + spec_.width) / dx +
                                    4.0 * layers * layers);
  }

  std::unique_ptr<Engine<2>> build(int) override {
    const double dx = spec_.physics.spacing, h = spec_.height, w = spec_.width;
    scenes::SoilDomain domain;
    domain.regions.push_back(geometry::Polygon{{{0.0, 0.0}, {w, 0.0}, {w, h}, {0.0, h}}, 0});
    domain.initial_stress = scenes::InitialStress::none;
    geometry::WallPolyline container, top;
    container.points = {{0.0, h}, {0.0, 0.0}, {w, 0.0}, {w, h}};  // soil on the left
    container.name = "sides and bottom";
    top.points = {{w, h}, {0.0, h}};
    top.name = "drained top";
    domain.walls = {container, top};
    scenes::DomainParticles built =
        scenes::build_domain(domain, dx, spec_.physics.smoothing_ratio * dx, spec_.physics.density,
                             spec_.seepage.gravity, false);
    std::vector<terms::WallHydraulics> conditions(built.walls.size());
    for (std::size_t e = 0; e < built.walls.size(); ++e) {
      if (built.wall_polyline[e] == 1) {
        conditions[e] = {terms::HydraulicWall::prescribed,
                         spec_.seepage.air_pressure - spec_.top_suction};
      }
    }
    const std::size_t soil = built.particles.soil_count;
    std::vector<double> initial(soil, spec_.seepage.air_pressure - spec_.initial_suction);
    depth_.resize(soil);
    rows_ = static_cast<int>(std::lround(h / dx));
    row_.resize(soil);
    for (std::size_t i = 0; i < soil; ++i) {
      depth_[i] = h - built.particles.position[i].y();
      row_[i] = std::clamp(static_cast<int>(std::floor(depth_[i] / dx)), 0, rows_ - 1);
    }
    auto engine = std::make_unique<Engine<2>>(spec_.physics, *model_, std::move(built.particles),
                                              std::move(built.walls), TermList<>{});
    engine->attach_seepage(std::make_unique<terms::Seepage<2>>(
        spec_.material, spec_.seepage, std::move(initial), std::move(conditions)));
    initial_water_ = engine->seepage()->water_volume();
    if (spec_.seepage.flowing_air()) initial_air_ = engine->seepage()->air_content();
    return engine;
  }
  double duration(int) const override { return spec_.duration(); }
  std::vector<std::string> columns() const override { return kColumns; }

  void measure(int, const Engine<2>& engine, double* out) override {
    const terms::Seepage<2>& seepage = *engine.seepage();
    const double t = engine.time();
    out[kTimeFactor] = spec_.time_factor(t);
    double error = 0.0;
    for (std::size_t i = 0; i < depth_.size(); ++i) {
      error = std::max(error, std::abs(seepage.suction(i) - spec_.series_suction(depth_[i], t)));
    }
    out[kError] = error / std::abs(spec_.range());
    out[kWater] = seepage.water_volume();
    out[kInflow] = seepage.boundary_inflow();
    out[kBalance] = (out[kWater] - initial_water_ - out[kInflow]) / initial_water_;
    const std::vector<double> rows = row_suction(seepage);
    const double dx = spec_.physics.spacing;
    const int quarter = std::min(rows_ - 1, int(0.25 * rows_)),
              half = std::min(rows_ - 1, int(0.5 * rows_));
    out[kQuarter] = rows[quarter];
    out[kSeriesQuarter] = spec_.series_suction((quarter + 0.5) * dx, t);
    out[kHalf] = rows[half];
    out[kSeriesHalf] = spec_.series_suction((half + 0.5) * dx, t);
    out[kBottom] = rows[rows_ - 1];
    out[kSeriesBottom] = spec_.series_suction((rows_ - 0.5) * dx, t);
  }

  void after_step(int, const Engine<2>& engine) override {
    const double now = spec_.time_factor(engine.time());
    while (next_profile_ < spec_.profile_time_factors.size() &&
           spec_.profile_time_factors[next_profile_] <= now * (1.0 + 1e-12)) {
      const std::vector<double> rows = row_suction(*engine.seepage());
      for (int r = 0; r < rows_; ++r) {
        const double depth = (r + 0.5) * spec_.physics.spacing;
        profiles_.push_back({spec_.profile_time_factors[next_profile_], now, depth, rows[r],
                             spec_.series_suction(depth, engine.time())});
      }
      ++next_profile_;
    }
  }
  void finish_case(int, const Engine<2>& engine) override {
    substeps_ = engine.seepage()->substeps();
    hydraulic_step_ = engine.time_step();
    if (spec_.seepage.flowing_air()) {
      final_air_ = engine.seepage()->air_content();
      air_inflow_ = engine.seepage()->air_inflow();
      air_iterations_ = engine.seepage()->air_iterations();
    }
    write_profiles(directory_);
  }

  nlohmann::json summary(LoopResult& result) override {
    nlohmann::json summary;
    summary["height"] = spec_.height;
    summary["width"] = spec_.width;
    summary["infiltration_coefficient"] = spec_.coefficient;
    summary["suction_range"] = spec_.range();
    summary["time_factor"] = spec_.end_time_factor;
    summary["hydraulic_time_step"] = hydraulic_step_;
    summary["hydraulic_substeps"] = substeps_;
    const double first = spec_.profile_time_factors.front();
    double worst = 0.0, worst_at = 0.0, balance = 0.0;
    for (const auto& row : result.rows) {
      balance = std::max(balance, std::abs(row[2 + kBalance]));
      if (row[2 + kTimeFactor] + 1e-12 < first) continue;
      if (row[2 + kError] > worst) {
        worst = row[2 + kError];
        worst_at = row[2 + kTimeFactor];
      }
    }
    summary["max_suction_error"] = worst;
    summary["max_suction_error_time_factor"] = worst_at;
    summary["max_suction_error_from_time_factor"] = first;
    summary["water_balance_error"] = balance;
    nlohmann::json at = nlohmann::json::array();
    for (std::size_t k = 0; k < next_profile_; ++k) {
      double error = 0.0, time_factor = 0.0;
      for (const auto& point : profiles_) {
        if (point.target != spec_.profile_time_factors[k]) continue;
        error = std::max(error, std::abs(point.suction - point.series));
        time_factor = point.time_factor;
      }
      at.push_back({{"time_factor", time_factor}, {"error", error / std::abs(spec_.range())}});
    }
    summary["profile_errors"] = at;
    summary["profiles"] = "profiles.csv";
    if (spec_.seepage.flowing_air()) {  // only then, so that atmospheric runs write what they wrote
      summary["air_content_initial"] = initial_air_;
      summary["air_content_end"] = final_air_;
      summary["air_inflow"] = air_inflow_;
      summary["air_balance_error"] = (final_air_ - initial_air_ - air_inflow_) / initial_air_;
      summary["air_iterations"] = air_iterations_;
    }
    return summary;
  }

  nlohmann::json write_outputs(const LoopResult&, const std::string& directory) override {
    nlohmann::json figures = nlohmann::json::array();
    if (next_profile_ > 0 &&
        run_gnuplot(figure_script(directory), directory + "/suction_profiles.png")) {
      figures.push_back("suction_profiles.png");
    }
    return figures;
  }

  void save(std::ostream& out) const override {
    using namespace binary;
    put(out, static_cast<unsigned long long>(next_profile_));
    put_vector(out, profiles_);
  }
  void restore(std::istream& in) override {
    using namespace binary;
    unsigned long long next = 0;
    get(in, next);
    next_profile_ = static_cast<std::size_t>(next);
    get_vector(in, profiles_);
  }

 private:
  // Mean suction of each lattice row (every particle of a row sits at the same depth).
  std::vector<double> row_suction(const terms::Seepage<2>& seepage) const {
    std::vector<double> sum(rows_, 0.0), count(rows_, 0.0);
    for (std::size_t i = 0; i < row_.size(); ++i) {
      sum[row_[i]] += seepage.suction(i);
      count[row_[i]] += 1.0;
    }
    for (int r = 0; r < rows_; ++r) sum[r] = count[r] > 0 ? sum[r] / count[r] : 0.0;
    return sum;
  }

  // profiles.csv: the SPH rows and, after them, the series on a fine depth grid, one block per
  // recorded time (blocks separated by two blank lines, gnuplot's `index`).
  void write_profiles(const std::string& directory) const {
    std::ostringstream sph, series;
    sph << std::setprecision(12) << "# time_factor_target,time_factor,depth,suction,series\n";
    series << std::setprecision(12) << "# time_factor,depth,series\n";
    for (std::size_t k = 0; k < next_profile_; ++k) {
      double time_factor = 0.0;
      if (k > 0) sph << "\n\n";
      for (const auto& point : profiles_) {
        if (point.target != spec_.profile_time_factors[k]) continue;
        time_factor = point.time_factor;
        sph << point.target << ',' << point.time_factor << ',' << point.depth << ','
            << point.suction << ',' << point.series << '\n';
      }
      if (k > 0) series << "\n\n";
      const double time = time_factor * spec_.height * spec_.height / spec_.coefficient;
      for (int n = 0; n <= 400; ++n) {
        const double depth = spec_.height * n / 400.0;
        series << time_factor << ',' << depth << ',' << spec_.series_suction(depth, time) << '\n';
      }
    }
    write_atomically(directory + "/profiles.csv", sph.str());
    write_atomically(directory + "/profiles_series.csv", series.str());
  }

  std::string figure_script(const std::string& directory) const {
    std::ostringstream script;
    script
        << "set datafile separator ','\nset grid\nset key below maxcols 5\n"
        << "set xlabel 'suction s = p_a - p_l (kPa)'\nset ylabel 'depth below the drained top "
           "(m)'\n"
        << "set yrange [" << spec_.height
        << ":0]\nset xrange [0:" << 1.05 * std::max(spec_.initial_suction, spec_.top_suction) / 1e3
        << "]\n"
        << "set title 'infiltration column (thesis 6.4.1): SPH (points) and Eq 6.81 (lines), dx = "
        << spec_.physics.spacing * 1e3 << " mm'\n"
        << "set for [k=1:" << next_profile_ << "] linetype k lw 1.5\nplot ";
    const std::string sph = "'" + directory + "/profiles.csv'";
    const std::string series = "'" + directory + "/profiles_series.csv'";
    for (std::size_t k = 0; k < next_profile_; ++k) {
      std::ostringstream label;
      label << "T_v = " << spec_.profile_time_factors[k];
      script << (k ? ", " : "") << series << " index " << k << " using ($3/1e3):2 with lines lt "
             << k + 1 << " notitle, " << sph << " index " << k
             << " every 2 using ($4/1e3):3 with points pt 7 ps 0.6 lt " << k + 1 << " title '"
             << label.str() << "'";
    }
    script << "\n";
    return script.str();
  }

  std::unique_ptr<Model> model_;
  ColumnSpec spec_;
  std::string directory_;
  std::vector<double> depth_;
  std::vector<int> row_;
  int rows_ = 0;
  double initial_water_ = 0.0;
  std::size_t next_profile_ = 0;
  std::vector<ProfilePoint> profiles_;
  long substeps_ = 0;
  double hydraulic_step_ = 0.0;
  double initial_air_ = 0.0, final_air_ = 0.0, air_inflow_ = 0.0;
  long air_iterations_ = 0;
};
}  // namespace

nlohmann::json run_infiltration_column(Config& config, const RunOptions& options) {
  InfiltrationColumnScene scene(config, options.directory);
  return run_loop(scene, options);
}

}  // namespace shearband::sph
