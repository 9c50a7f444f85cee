// The specimen scenes' shared machinery (scenes/specimen.hpp): the keys, the platens and the
// loading ramp, the history columns and the summary. The global response of the biaxial and
// triaxial tests is measured on the platens: axial stress = platen reaction / current mean
// cross-section. Terms: terms::ConfinedSpecimenTerms, and the nonlocal softening variable of
// terms/nonlocal_strain.hpp when [regularisation] mode = "nonlocal".
#include "sph/scenes/specimen.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <random>
#include <sstream>

#include "core/constants.hpp"
#include "core/errors.hpp"
#include "models/model_factory.hpp"
#include "sph/analysis/shear_band_measure.hpp"
#include "sph/output.hpp"
#include "sph/run_loop.hpp"
#include "sph/scenes/scene_support.hpp"

namespace shearband::sph {

std::vector<RingPoint> ring_layout(double radius, double dx) {
  std::vector<RingPoint> points;
  const int rings = std::max(1, static_cast<int>(std::lround(radius / dx - 0.5)));
  points.push_back({0.0, 0.0, 0.25 * kPi * dx * dx});
  for (int k = 1; k <= rings; ++k) {
    const int n = static_cast<int>(std::lround(2.0 * kPi * k));
    const double area = 2.0 * kPi * k * dx * dx / n;
    const double shift = (k % 2) * 0.5;  // stagger successive rings
    for (int m = 0; m < n; ++m) {
      const double angle = 2.0 * kPi * (m + shift) / n;
      points.push_back({k * dx * std::cos(angle), k * dx * std::sin(angle), area});
    }
  }
  return points;
}

namespace {

// [regularisation] (thesis §5.4): "fixed-kernel" sets the smoothing length h to `length`
// (Eq 5.26 with h fixed and the ratio h / dx following from it); "nonlocal" averages the
// softening variable over `length` = l_c (Eqs 5.27-5.28, terms/nonlocal_strain.hpp).
void read_regularisation(Config& config, const Model& model, PhysicsSettings& physics) {
  if (!config.has_section("regularisation")) return;
  ConfigSection section = config.section("regularisation");
  physics.regularisation = terms::RegularisationParameters::read(section);
  const terms::RegularisationParameters& regularisation = physics.regularisation;
  // The keys of the other modes are checked and accepted, so that one scene file switches mode
  // with one override (the studies of scripts/softening-resolution-study.sh).
  if (regularisation.mode == terms::RegularisationMode::none) {
    section.number_or("length", 0.0, Range::positive());
  }
  if (regularisation.mode != terms::RegularisationMode::nonlocal) {
    section.number_or("factor", regularisation.factor, Range::closed(0.0, 10.0));
  }
  if (regularisation.mode == terms::RegularisationMode::fixed_kernel) {
    // The thesis runs h = 1.25-2.5 dx (§5.5.1); beyond that range the cubic spline pairs or
    // holds too few neighbours.
    const double ratio = regularisation.length / physics.spacing;
    if (ratio < 1.0 || ratio > 3.0) {
      std::ostringstream message;
      message << "expected a smoothing length between 1 and 3 spacings (" << physics.spacing
              << " to " << 3.0 * physics.spacing << " m), found " << regularisation.length;
      section.fail("length", message.str());
    }
    physics.smoothing_ratio = ratio;
  }
  if (regularisation.mode == terms::RegularisationMode::nonlocal &&
      (model.internal_count() < 1 || model.internal_name(0) != "eps_p_eq")) {
    section.fail("mode",
                 "\"nonlocal\" averages eps_p_eq, the internal variable 0 of a "
                 "softening model: expected a model with it (mohr-coulomb-softening), "
                 "found " +
                     std::string(model.name()));
  }
}

SpecimenSpec read_spec(Config& config, const SpecimenShape& shape, std::unique_ptr<Model>& model) {
  SpecimenSpec spec;
  spec.type_name = shape.type();
  spec.loaded = shape.loaded();
  const int required = spec.type_name == "confined-disc" ? 0 : spec.type_name == "biaxial" ? 2 : 3;
  SceneHead head = read_scene_head(config, spec.type_name, required, required == 0 ? 2 : required);
  spec.dimension = head.dimension;
  spec.physics = head.physics;
  model = std::move(head.model);
  PhysicsSettings& physics = spec.physics;
  if (physics.gravity.enabled) {
    config.section("sph").fail("gravity", "the " + spec.type_name +
                                              " scene does not compose gravity: expected false, "
                                              "found true");
  }
  read_regularisation(config, *model, physics);

  ConfigSection geometry = config.section("geometry");
  shape.read_geometry(geometry, spec);
  if (spec.loaded) {
    spec.perturbation = geometry.number_or("perturbation", 0.0, Range::closed(0.0, 0.25));
    spec.seed = static_cast<unsigned>(geometry.integer_or("seed", 1, 0, 1000000000));
  }

  ConfigSection loading = config.section("loading");
  spec.confining_stress = loading.number("confining_stress", Range::stress_magnitude());
  physics.confinement.enabled = spec.confining_stress > 0.0;
  physics.confinement.pressure = spec.confining_stress;
  if (!spec.loaded) {
    spec.initial_confinement =
        loading.choice_or("initial_stress", "zero", {"zero", "confining"}) == "confining";
    spec.duration = loading.number("duration", Range::positive());
  } else {
    spec.initial_confinement =
        loading.choice_or("initial_stress", "confining", {"zero", "confining"}) == "confining";
    spec.free_cap = loading.choice_or("cap", "fixed", {"fixed", "free"}) == "free";
    spec.axial_strain = loading.number("axial_strain", Range::open(0.0, 0.5));
    spec.axial_velocity = loading.number_or("axial_velocity", 0.01, Range::positive());
    // 0.15 % is the ramp the 15 % runs of docs/validation.md had as 2 % of their loading time.
    spec.ramp_strain = loading.number_or("ramp_strain", 0.0015, Range::closed(0.0, 0.5));
    spec.band_strain = loading.number_or("band_strain", 0.03, Range::open(0.0, 0.5));
  }

  ConfigSection output = config.section_or_empty("output");
  if (output.has("measuring_points")) {
    spec.measuring_points = output.numbers("measuring_points", Range::any());
    if (spec.measuring_points.size() % spec.dimension != 0) {
      output.fail("measuring_points", "expected a flat list of " + std::to_string(spec.dimension) +
                                          " coordinates per point, found " +
                                          std::to_string(spec.measuring_points.size()) +
                                          " numbers");
    }
  }
  spec.run = RunSettings::read(config);
  spec.heterogeneity = read_heterogeneity(config);
  config.reject_unknown();
  return spec;
}

template <int D>
using VecD = Eigen::Matrix<double, D, 1>;

template <int D>
VecD<D> vector_of(const std::array<double, 3>& where) {
  VecD<D> r;
  for (int k = 0; k < D; ++k) r[k] = where[k];
  return r;
}

template <int D>
struct Setup {
  Particles<D> particles;
  std::vector<Wall<D>> walls;
  int bottom = -1, top = -1;
};

// Platen layers beyond the specimen: enough to fill the kernel support of a soil particle on
// the platen face.
double platen_layers(const PhysicsSettings& physics) {
  return std::ceil(2.0 * physics.smoothing_ratio) + 1.0;
}

template <int D>
Setup<D> build(const SpecimenSpec& spec, const SpecimenShape& shape) {
  Setup<D> setup;
  const double dx = spec.physics.spacing, rho = spec.physics.density;
  const Vector6 initial =
      spec.initial_confinement ? Vector6(-spec.confining_stress * identity6()) : Vector6::Zero();
  shape.place_soil(spec, [&](const std::array<double, 3>& where, double volume) {
    setup.particles.add(vector_of<D>(where), rho * volume, rho, initial, -1);
  });
  if (spec.loaded) {
    // Bottom platen fixed, top platen moving down at the axial velocity; both no slip.
    const int layers = static_cast<int>(platen_layers(spec.physics));
    Wall<D> bottom, top;
    bottom.axis = top.axis = 1;
    bottom.side = 1.0;
    bottom.plane = 0.0;
    top.side = -1.0;
    top.plane = spec.height;
    top.velocity[1] = -spec.axial_velocity;
    top.free_tangential = spec.free_cap;
    setup.walls = {bottom, top};
    setup.bottom = 0;
    setup.top = 1;
    for (int layer = 0; layer < layers; ++layer) {
      const double below = -(layer + 0.5) * dx, above = spec.height + (layer + 0.5) * dx;
      shape.place_platen(spec, layers, [&](const std::array<double, 3>& where, double volume) {
        VecD<D> r = vector_of<D>(where);
        r[1] = below;
        setup.particles.add(r, rho * volume, rho, Vector6::Zero(), 0);
        r[1] = above;
        setup.particles.add(r, rho * volume, rho, Vector6::Zero(), 1);
        setup.walls[1].mass += rho * volume;
      });
    }
  }
  if (spec.perturbation > 0.0) {
    std::mt19937 random(spec.seed);
    const double scale = 2.0 * spec.perturbation * dx / double(std::mt19937::max());
    auto& positions = setup.particles.position;
    for (std::size_t i = 0; i < setup.particles.soil_count; ++i) {
      for (int k = 0; k < D; ++k)
        positions[i][k] += scale * double(random()) - spec.perturbation * dx;
    }
  }
  return setup;
}

// Elastic strain energy of a stress (J/m3): p^2 / (2K) + q^2 / (6G).
// p and q as invariants() computes them, without its Lode angle (this runs at every history row).
double elastic_energy(const Vector6& stress, const ElasticConstants& elastic) {
  const double p = -trace(stress) / 3.0;
  const double q = std::sqrt(3.0 * 0.5 * deviator(stress).squaredNorm());
  return 0.5 * p * p / elastic.bulk + q * q / (6.0 * elastic.shear);
}

enum Column {
  kAxialStrain = 2,
  kDeviatoric,
  kMeanStress,
  kVolumetric,
  kRatio,
  kPlasticDissipation = 18,
  // The confined disc's columns after time.
  kDiscMean = 2,
  kDiscPlaneMean,
  kDiscKinetic,
  kDiscRatio
};

template <int D>
class SpecimenScene final : public Scene<D> {
 public:
  SpecimenScene(Config& config, const SpecimenShape& shape)
      : shape_(shape), config_(config), spec_(read_spec(config, shape, model_)) {
    loading_ = spec_.loaded;
    if (loading_) {
      // The platen speeds up linearly over ramp_time_ (reaching the ramp strain at full speed),
      // then moves at the axial velocity until the target axial strain.
      const double velocity = spec_.axial_velocity, travel = spec_.axial_strain * spec_.height;
      ramp_time_ = 2.0 * spec_.ramp_strain * spec_.height / velocity;
      loading_time_ = travel <= 0.5 * velocity * ramp_time_
                          ? std::sqrt(2.0 * travel * ramp_time_ / velocity)
                          : travel / velocity + 0.5 * ramp_time_;
    }
    band_strain_ = std::min(spec_.band_strain, spec_.axial_strain);
  }
  std::string name() const override { return spec_.type_name; }
  std::string fingerprint() const override {
    std::ostringstream text;
    const PhysicsSettings& physics = spec_.physics;
    text << std::setprecision(17) << spec_.type_name << " dimension=" << D
         << " model=" << model_->name() << " dx=" << physics.spacing
         << " h/dx=" << physics.smoothing_ratio << " courant=" << physics.courant
         << " width=" << spec_.width << " height=" << spec_.height << " radius=" << spec_.radius
         << " confining=" << spec_.confining_stress << " strain=" << spec_.axial_strain
         << " velocity=" << spec_.axial_velocity << " duration=" << spec_.duration
         << " cap=" << spec_.free_cap << " perturbation=" << spec_.perturbation
         << " seed=" << spec_.seed << " ramp=" << spec_.ramp_strain
         << " regularisation=" << static_cast<int>(physics.regularisation.mode) << ","
         << physics.regularisation.length << "," << physics.regularisation.factor;
    if (spec_.heterogeneity.enabled) {
      const WeibullParameters& field = spec_.heterogeneity.weibull;
      text << " heterogeneity=" << field.shape << "," << field.scale << "," << field.amplitude
           << "," << field.seed << "," << spec_.heterogeneity.young << spec_.heterogeneity.friction;
    }
    return text.str();
  }
  const Model& model() const override { return *model_; }
  const RunSettings& run_settings() const override { return spec_.run; }
  std::size_t estimated_particles() const override {
    return static_cast<std::size_t>(
        shape_.estimated_particles(spec_, platen_layers(spec_.physics)));
  }
  std::unique_ptr<Engine<D>> build(int) override {
    Setup<D> setup = sph::build<D>(spec_, shape_);
    top_ = setup.top;
    bottom_ = setup.bottom;
    // The measuring particle of thesis Fig 4.16: the soil particle nearest the specimen's centre.
    Eigen::Matrix<double, D, 1> middle = Eigen::Matrix<double, D, 1>::Zero();
    middle[1] = 0.5 * spec_.height;
    double nearest = 1e300;
    for (std::size_t i = 0; i < setup.particles.soil_count; ++i) {
      const double distance = (setup.particles.position[i] - middle).squaredNorm();
      if (distance < nearest) {
        nearest = distance;
        centre_particle_ = i;
      }
    }
    std::unique_ptr<Engine<D>> engine;
    if (spec_.heterogeneity.enabled) {
      // One model per soil particle from the file's [material] keys, scaled by its Weibull factor.
      ConfigSection material = config_.section("material");
      ConfigSection integration = config_.section_or_empty("integration");
      MaterialTable table = heterogeneous_table<D>(spec_.heterogeneity, material, integration,
                                                   spec_.physics.density, setup.particles);
      engine =
          std::make_unique<Engine<D>>(spec_.physics, std::move(table), std::move(setup.particles),
                                      std::move(setup.walls), terms::ConfinedSpecimenTerms{});
    } else {
      engine = std::make_unique<Engine<D>>(spec_.physics, *model_, std::move(setup.particles),
                                           std::move(setup.walls), terms::ConfinedSpecimenTerms{});
    }
    initial_volume_ = engine->soil_volume();
    initial_elastic_energy_ = elastic_energy_of(*engine);
    // The platen reactions of the initial state, with the platen at rest when it is ramped up.
    if (loading_ && ramp_time_ > 0.0) engine->walls()[top_].velocity.setZero();
    return engine;
  }
  double duration(int) const override { return loading_ ? loading_time_ : spec_.duration; }
  void move_boundaries(int, Engine<D>& engine) override {
    if (!loading_) return;
    const double t = engine.time() + 0.5 * engine.time_step();
    const double factor = ramp_time_ > 0.0 ? std::min(1.0, t / ramp_time_) : 1.0;
    engine.walls()[top_].velocity[1] = -spec_.axial_velocity * factor;
  }
  std::vector<std::string> columns() const override {
    if (!loading_)
      return {"mean_stress", "in_plane_mean_stress", "kinetic_energy", "kinetic_energy_ratio"};
    return {"axial_strain",
            "deviatoric_stress",
            "mean_stress",
            "volumetric_strain",
            "kinetic_energy_ratio",
            "axial_stress",
            "lateral_stress",
            "cap_velocity",
            "centre_p",
            "centre_q",
            "centre_lode",
            "boundary_p",
            "boundary_q",
            "boundary_lode",
            "contact_deviatoric_stress",
            "lateral_mean_stress",
            "plastic_dissipation"};
  }
  void measure(int, const Engine<D>& engine, double* out) override;
  void after_step(int, const Engine<D>& engine) override {
    if (!loading_ || band_measured_) return;
    const auto& walls = engine.walls();
    const double height = walls[top_].plane - walls[bottom_].plane;
    if (1.0 - height / spec_.height >= band_strain_) {
      band_at_strain_ = measure_band(engine);
      band_measured_ = true;
    }
  }
  void finish_case(int, const Engine<D>& engine) override;
  nlohmann::json summary(LoopResult& result) override;
  void write_data(const LoopResult& result, const std::string& directory) override;
  nlohmann::json write_outputs(const LoopResult& result, const std::string& directory) override;
  void save(std::ostream& out) const override {
    binary::put(out, static_cast<int>(band_measured_));
    save_shear_band(out, band_at_strain_);
    binary::put(out, static_cast<unsigned long long>(measuring_rows_.size()));
    for (const auto& row : measuring_rows_) binary::put_vector(out, row);
  }
  void restore(std::istream& in) override {
    int measured = 0;
    binary::get(in, measured);
    band_measured_ = measured != 0;
    restore_shear_band(in, band_at_strain_);
    unsigned long long rows = 0;
    binary::get(in, rows);
    measuring_rows_.resize(rows);
    for (auto& row : measuring_rows_) binary::get_vector(in, row, 14);
  }

 private:
  ShearBand measure_band(const Engine<D>& engine) const;
  // Elastic strain energy of the soil (J, per unit thickness in 2D).
  double elastic_energy_of(const Engine<D>& engine) const {
    const auto& particles = engine.particles();
    double energy = 0.0;
    for (std::size_t i = 0; i < particles.soil_count; ++i) {
      energy += particles.mass[i] / particles.density[i] *
                elastic_energy(particles.state[i].stress, model_->elastic());
    }
    return energy;
  }

  const SpecimenShape& shape_;
  std::unique_ptr<Model> model_;
  Config config_;  // its [material] and [integration] build the heterogeneous models
  SpecimenSpec spec_;
  bool loading_ = false;
  double loading_time_ = 0.0, ramp_time_ = 0.0, band_strain_ = 0.0;
  int top_ = -1, bottom_ = -1;
  std::size_t centre_particle_ = 0;
  double initial_volume_ = 0.0, initial_elastic_energy_ = 0.0;
  ShearBand band_at_strain_;
  bool band_measured_ = false;
  // Rows of measuring_points.csv: time, point, stress and strain components.
  std::vector<std::vector<double>> measuring_rows_;
  nlohmann::json final_;  // summary keys of the last state
  // x, y, deviatoric strain and mean stress of the final particles (figures).
  std::vector<std::array<double, 4>> final_particles_;
};

template <int D>
void SpecimenScene<D>::measure(int, const Engine<D>& engine, double* out) {
  const auto& particles = engine.particles();
  const std::size_t soil = particles.soil_count;
  double volume = 0.0, pressure = 0.0, plane = 0.0, out_of_plane = 0.0, lateral = 0.0;
  for (std::size_t i = 0; i < soil; ++i) {
    const double v = particles.mass[i] / particles.density[i];
    const Vector6& s = particles.state[i].stress;
    volume += v;
    out_of_plane += v * s(2);
    lateral -= v * (D == 2 ? s(0) : 0.5 * (s(0) + s(2)));
    pressure += v * (-(s(0) + s(1) + s(2)) / 3.0);
    plane += v * (D == 2 ? -(s(0) + s(1)) / 2.0 : -(s(0) + s(1) + s(2)) / 3.0);
  }
  pressure /= volume;
  plane /= volume;
  const double kinetic = engine.kinetic_energy();
  const double work = std::abs(engine.internal_work());
  const double ratio = work > 0.0 ? kinetic / work : 0.0;
  double* row = out - 2;  // indexed by Column
  if (loading_) {
    const auto& walls = engine.walls();
    const double current_height = walls[top_].plane - walls[bottom_].plane;
    const double axial_strain = 1.0 - current_height / spec_.height;
    const double area = volume / current_height;
    const double reaction = 0.5 * (walls[top_].reaction[1] - walls[bottom_].reaction[1]);
    // The reaction holds the confining term's pair forces with the platen (terms/
    // confining_boundary.hpp), so it is the deviator force, as a triaxial cell's ram measures it.
    const double deviatoric = reaction / area;
    // The same reaction over the platens' contact area: the volume of soil within one spacing
    // of a platen divided by the spacing (the lattice's width or cross-section at the start;
    // with a fixed, no-slip cap the contact keeps it while the specimen bulges between).
    double contact = 0.0;
    const double dx = spec_.physics.spacing;
    for (std::size_t i = 0; i < soil; ++i) {
      const double y = particles.position[i][1];
      if (y - walls[bottom_].plane < dx || walls[top_].plane - y < dx) {
        contact += particles.mass[i] / particles.density[i];
      }
    }
    contact /= 2.0 * dx;
    const double contact_deviatoric = contact > 0.0 ? reaction / contact : 0.0;
    const double axial_stress = deviatoric + spec_.confining_stress;
    // Plastic dissipation per unit initial volume: the stress work less the change of the
    // stored elastic energy (the energy measure of the chapter 5 resolution study).
    const double dissipation =
        (work - (elastic_energy_of(engine) - initial_elastic_energy_)) / initial_volume_;
    // Stress paths of Fig 4.16: the centre particle's invariants, and the boundary's from the
    // platen stress and the confinement (in 2D with the specimen's mean sigma_zz).
    const Invariants centre = invariants(particles.state[centre_particle_].stress);
    Vector6 boundary = Vector6::Zero();
    boundary(0) = -spec_.confining_stress;
    boundary(1) = -axial_stress;
    boundary(2) = D == 3 ? -spec_.confining_stress : out_of_plane / volume;
    const Invariants global = invariants(boundary);
    constexpr double degrees = 180.0 / kPi;
    const double values[] = {axial_strain,
                             deviatoric,
                             pressure,
                             1.0 - volume / initial_volume_,
                             ratio,
                             axial_stress,
                             spec_.confining_stress,
                             walls[top_].velocity[0],
                             centre.p,
                             centre.q,
                             centre.lode * degrees,
                             global.p,
                             global.q,
                             global.lode * degrees,
                             contact_deviatoric,
                             lateral / volume,
                             dissipation};
    std::copy(std::begin(values), std::end(values), row + kAxialStrain);
  } else {
    row[kDiscMean] = pressure;
    row[kDiscPlaneMean] = plane;
    row[kDiscKinetic] = kinetic;
    row[kDiscRatio] = ratio;
  }
  const std::size_t points = spec_.measuring_points.size() / D;
  for (std::size_t p = 0; p < points; ++p) {
    Eigen::Matrix<double, D, 1> where;
    for (int k = 0; k < D; ++k) where[k] = spec_.measuring_points[p * D + k];
    Vector6 stress, strain;
    if (!engine.interpolate(where, stress, strain)) continue;
    const Vector6 s = components_from_mandel(stress), e = components_from_mandel(strain);
    std::vector<double> reading = {engine.time(), double(p)};
    for (int k = 0; k < 6; ++k) reading.push_back(s(k));
    for (int k = 0; k < 6; ++k) reading.push_back(e(k));
    measuring_rows_.push_back(std::move(reading));
  }
}

// Shear-band inclination of the deviatoric strain field in the x-y plane (in 3D among the
// particles of the central slice), away from the platens and the bulging free sides. It is
// measured at `band_strain` axial strain, while the bands are still distinct (thesis Fig 4.9a
// at 2 %), and again at the end, when the bands have thickened and crossed.
template <int D>
ShearBand SpecimenScene<D>::measure_band(const Engine<D>& engine) const {
  const auto& particles = engine.particles();
  const auto& walls = engine.walls();
  const std::size_t soil = particles.soil_count;
  std::vector<double> bx, by, bd;
  const double margin = 2.0 * engine.kernel().support();
  double centre = 0.0;
  for (std::size_t i = 0; i < soil; ++i) centre += particles.position[i][0] / soil;
  const double half_width = D == 2 ? 0.5 * spec_.width : spec_.radius;
  const double bottom = walls[bottom_].plane, top = walls[top_].plane;
  for (std::size_t i = 0; i < soil; ++i) {
    const auto& r = particles.position[i];
    if (D == 3 && std::abs(r[D - 1]) > spec_.physics.spacing) continue;
    if (r[1] < bottom + margin || r[1] > top - margin) continue;
    if (std::abs(r[0] - centre) > 0.8 * half_width) continue;
    bx.push_back(r[0]);
    by.push_back(r[1]);
    bd.push_back(deviatoric_strain(particles.strain[i]));
  }
  return measure_shear_band(bx, by, bd, spec_.physics.spacing);
}

template <int D>
void SpecimenScene<D>::finish_case(int, const Engine<D>& engine) {
  const auto& particles = engine.particles();
  const std::size_t soil = particles.soil_count;
  final_ = nlohmann::json::object();
  final_["integrator"] = spec_.physics.integrator == Integrator::rk4 ? "rk4" : "leap-frog";
  final_particles_.clear();
  std::vector<double> plane_stress(soil);
  for (std::size_t i = 0; i < soil; ++i) {
    const Vector6& s = particles.state[i].stress;
    plane_stress[i] = D == 2 ? -(s(0) + s(1)) / 2.0 : -(s(0) + s(1) + s(2)) / 3.0;
    if (D == 3 && std::abs(particles.position[i][D - 1]) > spec_.physics.spacing) continue;
    final_particles_.push_back({particles.position[i][0], particles.position[i][1],
                                deviatoric_strain(particles.strain[i]), plane_stress[i]});
  }
  if (loading_) {
    const ShearBand last = measure_band(engine);
    const ShearBand& at_strain = band_measured_ ? band_at_strain_ : last;
    final_["shear_band_angle"] = at_strain.inclination;
    final_["shear_band_angle_valid"] = at_strain.valid;
    final_["shear_band_contrast"] = at_strain.contrast;
    final_["shear_band_thickness"] = at_strain.valid ? at_strain.thickness : 0.0;
    final_["shear_band_angle_final"] = last.inclination;
    final_["shear_band_angle_final_valid"] = last.valid;
    final_["shear_band_thickness_final"] = last.valid ? last.thickness : 0.0;
    final_["shear_band_at_strain"] = shear_band_json(at_strain);
    final_["shear_band_final"] = shear_band_json(last);
    return;
  }
  double mean = 0.0, volume = 0.0, spread = 0.0, worst = 0.0;
  for (std::size_t i = 0; i < soil; ++i) {
    const double v = particles.mass[i] / particles.density[i];
    mean += v * plane_stress[i];
    volume += v;
  }
  mean /= volume;
  for (std::size_t i = 0; i < soil; ++i) {
    const double v = particles.mass[i] / particles.density[i];
    spread += v * (plane_stress[i] - mean) * (plane_stress[i] - mean);
    worst = std::max(worst, std::abs(plane_stress[i] - spec_.confining_stress));
  }
  spread = std::sqrt(spread / volume);
  const double sc = std::max(spec_.confining_stress, 1e-300);
  final_["mean_stress"] = mean;
  final_["mean_stress_error"] = std::abs(mean - spec_.confining_stress) / sc;
  final_["mean_stress_scatter"] = spread / sc;
  final_["max_stress_error"] = worst / sc;
  final_["mean_stress_definition"] =
      D == 2 ? "in-plane -(sig_xx + sig_yy)/2, volume average" : "-tr(sig)/3, volume average";
}

template <int D>
nlohmann::json SpecimenScene<D>::summary(LoopResult& result) {
  nlohmann::json summary = final_;
  const double last_ratio =
      result.rows.empty() ? 0.0 : result.rows.back()[loading_ ? kRatio : kDiscRatio];
  summary["final_kinetic_energy_ratio"] = last_ratio;
  if (!loading_) return summary;
  double peak = -1e300, strain_at_peak = 0.0, max_ratio_after_start = 0.0;
  for (const auto& row : result.rows) {
    if (row[kDeviatoric] > peak) {
      peak = row[kDeviatoric];
      strain_at_peak = row[kAxialStrain];
    }
    if (row[kAxialStrain] > 0.1 * spec_.axial_strain) {
      max_ratio_after_start = std::max(max_ratio_after_start, row[kRatio]);
    }
  }
  summary["peak_deviatoric_stress"] = peak;
  summary["axial_strain_at_peak"] = strain_at_peak;
  summary["shear_band_strain"] = band_strain_;
  summary["confining_stress"] = spec_.confining_stress;
  summary["specimen_height"] = spec_.height;  // of the lattice (a whole number of spacings)
  summary["cap"] = spec_.free_cap ? "free" : "fixed";
  summary["max_kinetic_energy_ratio"] = max_ratio_after_start;
  summary["ramp_strain"] = spec_.ramp_strain;
  summary["plastic_dissipation"] =
      result.rows.empty() ? 0.0 : result.rows.back()[kPlasticDissipation];
  summary["regularisation"] = terms::regularisation_name(spec_.physics.regularisation.mode);
  return summary;
}

template <int D>
void SpecimenScene<D>::write_data(const LoopResult&, const std::string& directory) {
  const std::string dir = directory + "/";
  if (!measuring_rows_.empty()) {
    std::ostringstream measuring;
    measuring << std::setprecision(10)
              << "time,point,sig_xx,sig_yy,sig_zz,sig_yz,sig_xz,sig_xy,eps_xx,eps_yy,eps_zz,"
                 "eps_yz,eps_xz,eps_xy\n";
    for (const auto& row : measuring_rows_) {
      measuring << row[0] << ',' << static_cast<long>(row[1]);
      for (std::size_t k = 2; k < row.size(); ++k) measuring << ',' << row[k];
      measuring << '\n';
    }
    write_atomically(dir + "measuring_points.csv", measuring.str());
  }
}

template <int D>
nlohmann::json SpecimenScene<D>::write_outputs(const LoopResult&, const std::string& directory) {
  const std::string dir = directory + "/";
  std::ostringstream scatter;
  scatter << std::setprecision(8);
  for (const auto& p : final_particles_) {
    scatter << p[0] << ' ' << p[1] << ' ' << p[2] << ' ' << p[3] << '\n';
  }
  const std::string data = dir + "final_particles.dat";
  write_atomically(data, scatter.str());
  nlohmann::json figures = nlohmann::json::array();
  const double point = std::max(
      0.2,
      std::min(1.2, 60.0 / std::sqrt(double(std::max<std::size_t>(1, final_particles_.size())))));
  std::ostringstream style;
  style << "set size ratio -1\nset palette rgbformulae 22,13,-31\nunset key\n"
           "set xlabel 'x (m)'\nset ylabel 'y (m)'\n";
  if (run_gnuplot(style.str() + "set title 'deviatoric strain, final frame'\nplot '" + data +
                      "' using 1:2:3 with points pt 7 ps " + std::to_string(point) + " palette",
                  dir + "deviatoric_strain.png")) {
    figures.push_back("deviatoric_strain.png");
  }
  std::ostringstream curve;
  curve << "set datafile separator ','\nset key autotitle columnhead\nset grid\n";
  if (loading_) {
    curve << "set xlabel 'axial strain (%)'\nset ylabel 'deviatoric stress (kPa)'\n"
          << "set title '" << spec_.type_name << ", " << spec_.confining_stress / 1e3 << " kPa, "
          << (spec_.free_cap ? "free" : "fixed") << " cap'\n"
          << "plot '" << dir << "history.csv' using ($2*100):($3/1e3) with lines lw 2 "
          << "title 'SPH (platen reaction)'";
    if (run_gnuplot(curve.str(), dir + "deviatoric_stress.png")) {
      figures.push_back("deviatoric_stress.png");
    }
  } else {
    curve << "set xlabel 'time (s)'\nset ylabel 'mean stress (kPa)'\n"
          << "plot '" << dir << "history.csv' using 1:($3/1e3) with lines lw 2 title 'SPH', "
          << spec_.confining_stress / 1e3 << " with lines dt 2 title 'confining stress'";
    if (run_gnuplot(curve.str(), dir + "mean_stress.png")) figures.push_back("mean_stress.png");
    std::ostringstream map;
    map << style.str() << "set title 'mean stress (Pa), final frame'\nplot '" << data
        << "' using 1:2:4 with points pt 7 ps " << point << " palette";
    if (run_gnuplot(map.str(), dir + "mean_stress_map.png")) {
      figures.push_back("mean_stress_map.png");
    }
  }
  std::error_code error;
  std::filesystem::remove(data, error);
  return figures;
}

}  // namespace

nlohmann::json run_specimen(Config& config, const RunOptions& options, const SpecimenShape& shape,
                            int dimension) {
  if (dimension == 2) {
    SpecimenScene<2> scene(config, shape);
    return run_loop(scene, options);
  }
  SpecimenScene<3> scene(config, shape);
  return run_loop(scene, options);
}

}  // namespace shearband::sph
