// The pore fluid in the mixture momentum (sph/terms/pore_pressure.hpp, thesis Eqs 6.11-6.12 and
// 6.38/6.68) and the staggered hydro-mechanical scheme (sph/hydro_mechanics.cpp), at dx = 5 cm,
// against closed forms (the columns are laterally confined: fixed base, rollers, open top):
// - coupling sign: a free block without gravity has zero total stress at rest, so a uniform
//   pore-fluid pressure p^F = S_r p_l (p_a = 0) must leave the skeleton with sigma' = S_r p_l in
//   the plane (tension positive; in soil-mechanics terms the effective stress changes by minus
//   S_r times the pressure change) and 2 nu S_r p_l out of it (plane strain);
// - zero suction: the same scene with the term composed, p^F = 0 and a suction model at s = 0
//   gives the bits of the dry model, also through the staggered scheme's relaxation;
// - a saturated column with the hydrostatic p_l = gamma_w (H - y) under gravity comes to rest
//   with sigma'_yy = -(gamma - gamma_w)(H - y) (Terzaghi's effective stress) and a base reaction
//   equal to the whole weight.
#include <catch2/catch.hpp>
#include <cmath>
#include <map>

#include "config/config.hpp"
#include "models/effective_stress.hpp"
#include "models/model_factory.hpp"
#include "scene_test_support.hpp"
#include "sph/scenes/gravity_scene_support.hpp"
#include "sph/terms/seepage.hpp"

using namespace shearband;
using namespace shearband::sph;
using geometry::Point;

namespace {

constexpr double kDensity = 2000.0, kGravity = 9.81, kSpacing = 0.05;
constexpr double kWidth = 0.5, kHeight = 1.0, kPoisson = 0.3;

std::unique_ptr<Model> model_from(const std::string& text) {
  Config config = Config::from_string(text, "material.toml");
  ConfigSection material = config.section("material");
  ConfigSection integration = config.section_or_empty("integration");
  return make_model(material, integration);
}

scenes::DomainParticles confined_column(scenes::InitialStress initial, double k0 = 0.0) {
  scenes::SoilDomain domain = testing::confined_column(kWidth, kHeight);
  domain.initial_stress = initial;
  domain.earth_pressure_coefficient = k0;
  return scenes::build_domain(domain, kSpacing, 1.2 * kSpacing, kDensity, kGravity, false);
}

PhysicsSettings settings(bool gravity) {
  PhysicsSettings physics;
  physics.spacing = kSpacing;
  physics.density = kDensity;
  physics.courant = 0.2;
  physics.gravity.enabled = gravity;
  physics.damping.enabled = true;
  return physics;
}

MaterialTable table(std::unique_ptr<Model> model) {
  MaterialTable materials;
  materials.add(std::move(model), kDensity);
  return materials;
}

const char* kElastic = "[material]\nmodel = \"linear-elastic\"\nE = 10.0e6\nnu = 0.3\n";

// Row means (by initial height) of the stress, compared with expected(y0) for the rows at least
// `skip` below the open top; returns the largest error in units of `scale`.
struct RowErrors {
  double vertical = 0.0, lateral = 0.0;
};
template <class Expected>
RowErrors row_errors(const Engine<2>& engine, const std::vector<Point>& start, double skip,
                     double scale, Expected expected) {
  const auto& particles = engine.particles();
  std::map<long, Vector6> sums;
  std::map<long, int> counts;
  for (std::size_t i = 0; i < particles.soil_count; ++i) {
    const long row = std::lround(start[i].y() / kSpacing - 0.5);
    sums.emplace(row, Vector6::Zero()).first->second +=
        components_from_mandel(particles.state[i].stress);
    ++counts[row];
  }
  RowErrors errors;
  const double k0 = kPoisson / (1.0 - kPoisson);
  for (const auto& [row, sum] : sums) {
    const double y0 = (row + 0.5) * kSpacing;
    if (kHeight - y0 < skip) continue;
    const Vector6 mean = sum / counts[row];
    const double vertical = expected(y0);

    errors.vertical = std::max(errors.vertical, std::abs(mean(1) - vertical) / scale);
    errors.lateral = std::max(errors.lateral, std::abs(mean(0) - k0 * vertical) / scale);
  }
  return errors;
}

std::vector<Point> soil_positions(const Engine<2>& engine) {
  const auto& p = engine.particles();
  return {p.position.begin(), p.position.begin() + p.soil_count};
}

}  // namespace

TEST_CASE("pore pressure: a uniform p^F moves the skeleton's stress by S_r p_l, with its sign",
          "[sph][unsaturated]") {
  struct Case {
    double saturation, liquid_pressure;
  };
  // A free 1 m square (no walls, no gravity): at rest its total stress vanishes everywhere, so
  // sigma'_xx = sigma'_yy = p^F = S_r p_l, and sigma'_zz = 2 nu S_r p_l (plane strain, Hooke). A
  // suction (p_l < 0) compresses the skeleton; a positive pore pressure pulls it apart.
  for (const Case c : {Case{0.6, -50.0e3}, Case{1.0, 20.0e3}}) {
    scenes::SoilDomain domain;
    domain.regions.push_back({{Point(0, 0), Point(1, 0), Point(1, 1), Point(0, 1)}, 0});
    domain.initial_stress = scenes::InitialStress::none;
    auto engine = scenes::make_unsaturated_engine(
        settings(false), table(model_from(kElastic)),
        scenes::build_domain(domain, kSpacing, 1.2 * kSpacing, kDensity, kGravity, false));
    const std::vector<Point> start = soil_positions(*engine);
    const double pressure = pore_fluid_pressure(c.saturation, c.liquid_pressure, 0.0);
    engine->set_pore_fluid_pressure(std::vector<double>(start.size(), pressure));
    const bool settled = engine->relax(500, 40000, 1e-6);
    CHECK(settled);
    const double expected = c.saturation * c.liquid_pressure;
    // Particles two kernel supports (4.8 dx) inside every edge, where the free surface no longer
    // truncates their kernel or their neighbours'.
    const double skip = 4.8 * kSpacing;
    double in_plane = 0.0, out_of_plane = 0.0;
    int checked = 0;
    for (std::size_t i = 0; i < start.size(); ++i) {
      const Point& r = start[i];
      if (std::min({r.x(), r.y(), 1.0 - r.x(), 1.0 - r.y()}) < skip) continue;
      const Vector6 stress = components_from_mandel(engine->particles().state[i].stress);
      in_plane = std::max({in_plane, std::abs(stress(0) - expected), std::abs(stress(1) - expected),
                           std::abs(stress(5))});
      out_of_plane = std::max(out_of_plane, std::abs(stress(2) - 2.0 * kPoisson * expected));
      ++checked;
    }
    INFO("S_r = " << c.saturation << ", p_l = " << c.liquid_pressure << ": " << checked
                  << " particles, largest in-plane error " << in_plane << " Pa, sigma'_zz error "
                  << out_of_plane << " Pa, of " << std::abs(expected));
    CHECK(checked > 50);
    // Measured: 1.0 Pa in the plane, 0.4 Pa out of it, of 30 kPa (the relaxation's residue).
    CHECK(in_plane < 1e-3 * std::abs(expected));
    CHECK(out_of_plane < 1e-3 * std::abs(expected));
  }
}

namespace {
const char* kSoftening =
    "[material]\nmodel = \"mohr-coulomb-softening\"\nE = 10.0e6\nnu = 0.3\ncohesion = 1.0e3\n"
    "friction_angle = 20.0\ndilation_angle = 0.0\nfriction_angle_residual = 15.0\n"
    "cohesion_residual = 0.0\nsoftening_rate = 20.0\n";
const char* kSuctionModel =
    "[material]\nmodel = \"suction-mohr-coulomb\"\nE = 10.0e6\nnu = 0.3\ncohesion = 1.0e3\n"
    "friction_angle = 20.0\ndilation_angle = 0.0\nfriction_angle_residual = 15.0\n"
    "cohesion_residual = 0.0\nsoftening_rate = 20.0\nA = 5.0\nB = 1.0\nc_max = 15.0e3\n"
    "p_atm = 101.0e3\n";

void require_same_bits(const Engine<2>& dry, const Engine<2>& wet) {
  const auto &a = dry.particles(), &b = wet.particles();
  REQUIRE(a.soil_count == b.soil_count);
  std::size_t differing = 0;
  for (std::size_t i = 0; i < a.soil_count; ++i) {
    if (a.position[i] != b.position[i] || a.velocity[i] != b.velocity[i] ||
        a.state[i].stress != b.state[i].stress ||
        a.state[i].internal[0] != b.state[i].internal[0]) {
      ++differing;
    }
  }
  CHECK(differing == 0);
}

// The dry column under gravity from zero stress: the weak Mohr-Coulomb soil yields (K0 of
// elasticity, 0.43, is below its active coefficient), so plastic updates are compared too.
std::unique_ptr<Engine<2>> column(const char* material, bool unsaturated) {
  auto domain = confined_column(scenes::InitialStress::none);
  return unsaturated ? scenes::make_unsaturated_engine(settings(true), table(model_from(material)),
                                                       std::move(domain))
                     : scenes::make_gravity_engine(settings(true), table(model_from(material)),
                                                   std::move(domain));
}
}  // namespace

TEST_CASE("pore pressure: zero suction reduces to the dry model bit for bit",
          "[sph][unsaturated]") {
  const long steps = 1500;
  auto dry = column(kSoftening, false);
  for (long k = 0; k < steps; ++k) dry->step();
  double plastic = 0.0;
  for (std::size_t i = 0; i < dry->particles().soil_count; ++i) {
    plastic = std::max(plastic, dry->particles().state[i].internal[0]);
  }
  REQUIRE(plastic > 0.0);  // the comparison covers plastic updates

  SECTION("the term composed with p^F = 0 and the suction model at s = 0") {
    auto wet = column(kSuctionModel, true);
    const std::size_t soil = wet->particles().soil_count;
    wet->set_pore_fluid_pressure(std::vector<double>(soil, 0.0));
    wet->set_suction(std::vector<double>(soil, 0.0));
    for (long k = 0; k < steps; ++k) wet->step();
    require_same_bits(*dry, *wet);
  }
  SECTION("the staggered scheme: a saturated stage at p_l = p_a = 0 relaxes as the dry steps") {
    auto wet = column(kSuctionModel, true);
    const std::size_t soil = wet->particles().soil_count;
    terms::HydraulicMaterial water;
    water.retention.law = RetentionCurve::Law::linear;
    water.retention.linear.slope = 1e-6;
    water.permeability.liquid = 1e-6;
    terms::SeepageParameters hydraulics;  // no elevation head: p_l = 0 is steady
    terms::CouplingParameters coupling;
    coupling.porosity_update = false;  // a rigid skeleton's storage (skeleton_compressibility 0)
    coupling.minimum_steps = 500;
    coupling.maximum_steps = steps;  // the relaxation stops at the dry run's length
    coupling.kinetic_energy_ratio = 1e-30;
    wet->couple_seepage(std::make_unique<terms::Seepage<2>>(
                            water, hydraulics, std::vector<double>(soil, 0.0),
                            std::vector<terms::WallHydraulics>(wet->walls().size())),
                        coupling);
    wet->step();
    REQUIRE(wet->relaxation().steps == steps);
    REQUIRE(wet->suction().size() == soil);
    for (std::size_t i = 0; i < soil; ++i) REQUIRE(wet->pore_fluid_pressure()[i] == 0.0);
    require_same_bits(*dry, *wet);
  }
}

TEST_CASE("pore pressure: a hydrostatic saturated column carries (gamma - gamma_w) z effectively",
          "[sph][unsaturated]") {
  auto engine = scenes::make_unsaturated_engine(settings(true), table(model_from(kElastic)),
                                                confined_column(scenes::InitialStress::none));
  const std::vector<Point> start = soil_positions(*engine);
  const double unit_weight_water = 1000.0 * kGravity;
  std::vector<double> pressure(start.size());
  for (std::size_t i = 0; i < start.size(); ++i) {
    pressure[i] = unit_weight_water * (kHeight - start[i].y());  // water table at the top
  }
  terms::HydraulicMaterial water;
  water.retention.law = RetentionCurve::Law::linear;
  water.retention.linear.slope = 1e-6;
  water.permeability.liquid = 1e-6;
  terms::SeepageParameters hydraulics;
  hydraulics.elevation_head = true;  // p_l + gamma_w y uniform: the hydrostatic field is steady
  terms::CouplingParameters coupling;
  coupling.porosity_update = false;  // a rigid skeleton's storage (skeleton_compressibility 0)
  coupling.minimum_steps = 500;
  coupling.maximum_steps = 40000;
  coupling.kinetic_energy_ratio = 1e-6;
  engine->couple_seepage(
      std::make_unique<terms::Seepage<2>>(
          water, hydraulics, pressure, std::vector<terms::WallHydraulics>(engine->walls().size())),
      coupling);
  engine->step();
  CHECK(engine->relaxation().last_settled);
  // Saturated: S_r = 1, p^F = p_l (Eq 6.11).
  for (std::size_t i = 0; i < start.size(); ++i) {
    REQUIRE(engine->pore_fluid_pressure()[i] == Approx(pressure[i]).margin(1e-6));
  }
  // sigma'_yy = sigma_yy + p_l = -(rho g - gamma_w)(H - y0): the weight above the particle's
  // initial centre less the pore pressure there.
  const double buoyant = kDensity * kGravity - unit_weight_water;
  const RowErrors errors = row_errors(*engine, start, 4.8 * kSpacing, buoyant * kHeight,
                                      [&](double y0) { return -buoyant * (kHeight - y0); });
  // Measured 1.0 % and 0.65 %; the dry column from zero stress of test_gravity_scenes.cpp has
  // 2.5 % at the same depth, its bound is 3 %.
  INFO("sigma'_yy error " << errors.vertical << ", sigma'_xx error " << errors.lateral
                          << " (of (gamma - gamma_w) H)");
  CHECK(errors.vertical < 0.03);
  CHECK(errors.lateral < 0.03);
  // The base carries the whole mixture's weight (total stress).
  double reaction = 0.0;
  for (const auto& wall : engine->walls()) {
    if (wall.axis == 1 && wall.side > 0.0) reaction -= wall.reaction.y();
  }
  const double weight = kDensity * start.size() * kSpacing * kSpacing * kGravity;
  CHECK(reaction == Approx(weight).epsilon(0.01));
}

namespace {
// The column of the test below after its soak: what it asserts, and the base's reaction.
struct Soaked {
  double start_mass, mass, inflow, volume, reaction;
  RowErrors errors;
};
Soaked soak(bool weighed, double suction, double slope, double porosity, double bulk,
            double density) {
  auto engine = scenes::make_unsaturated_engine(settings(true), table(model_from(kElastic)),
                                                confined_column(scenes::InitialStress::none));
  const std::vector<Point> start = soil_positions(*engine);
  terms::HydraulicMaterial water;
  water.retention.law = RetentionCurve::Law::linear;
  water.retention.linear.slope = slope;
  water.permeability.liquid = 1e-6;
  water.porosity = porosity;
  water.liquid_bulk_modulus = bulk;
  terms::SeepageParameters hydraulics;
  terms::CouplingParameters coupling;
  coupling.porosity_update = false;  // a rigid skeleton's storage (skeleton_compressibility 0)
  coupling.minimum_steps = 500;
  coupling.maximum_steps = 40000;
  coupling.kinetic_energy_ratio = 1e-6;
  coupling.water_weight = weighed;
  engine->couple_seepage(std::make_unique<terms::Seepage<2>>(
                             water, hydraulics, std::vector<double>(start.size(), -suction),
                             std::vector<terms::WallHydraulics>(engine->walls().size())),
                         coupling);
  auto soil_mass = [&] {
    double mass = 0.0;
    for (std::size_t i = 0; i < start.size(); ++i) mass += engine->particles().mass[i];
    return mass;
  };
  Soaked soaked{};
  engine->relax_to_stage();
  soaked.start_mass = soil_mass();
  std::vector<std::size_t> all(start.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  engine->coupled_seepage()->hold_only(all, 0.0);
  engine->relax_to_stage();
  REQUIRE(engine->relaxation().last_settled);
  soaked.mass = soil_mass();
  soaked.inflow = engine->seepage()->boundary_inflow();
  soaked.volume = engine->soil_volume();
  for (const auto& wall : engine->walls()) {
    if (wall.axis == 1 && wall.side > 0.0) soaked.reaction -= wall.reaction.y();
  }
  soaked.errors = row_errors(*engine, start, 4.8 * kSpacing, density * kGravity * kHeight,
                             [&](double y0) { return -density * kGravity * (kHeight - y0); });
  return soaked;
}
}  // namespace

TEST_CASE("pore pressure: the water a column takes in is weighed into the mixture's weight",
          "[sph][unsaturated]") {
  // A column at 100 kPa of suction on the linear curve S_r = 1 - a_s s (Eq 6.77; S_r0 = 0.8)
  // is soaked to p_l = 0 (S_r = 1) at once and relaxed. Without elevation head a uniform
  // pressure is steady, so the held pressure is the whole flow. Its mixture density is then
  // that of Eq 6.38 wet: rho0 + rho_l n (Theta_1 - Theta_0) per unit volume, Theta = S_r
  // exp(p_l / K_l) the liquid content per pore volume of Eq 6.26 (computed here from the
  // curve's formula), 3 % above the file's; p^F = 0, so sigma' = sigma.
  const double suction = 1.0e5, slope = 2.0e-6, porosity = 0.3, bulk = 2.15e9;
  const double wet_density =
      kDensity + 1000.0 * porosity * (1.0 - (1.0 - slope * suction) * std::exp(-suction / bulk));
  const double volume = kWidth * kHeight;  // the particles' at the start
  const Soaked wet = soak(true, suction, slope, porosity, bulk, wet_density);
  const Soaked dry = soak(false, suction, slope, porosity, bulk, kDensity);
  for (const Soaked* run : {&wet, &dry}) {
    CHECK(run->start_mass == Approx(kDensity * volume).epsilon(1e-14));  // the file's density
    CHECK(run->inflow == Approx((wet_density - kDensity) / 1000.0 * volume).epsilon(1e-12));
    // The particles keep their volumes (mass and density scaled together), less the elastic
    // settlement (7e-4): the water's weight at constant density would add 3 %.
    CHECK(run->volume == Approx(volume).epsilon(2e-3));
  }
  CHECK(wet.mass == Approx(kDensity * volume + 1000.0 * wet.inflow).epsilon(1e-13));
  CHECK(dry.mass == Approx(kDensity * volume).epsilon(1e-14));
  // The base's reaction reads 1 % low in both runs (measured 0.990 of the weight), so the water's
  // weight is asserted in the ratio of the two, to 0.1 % of the 3 % it adds.
  CHECK(wet.reaction == Approx(wet_density * volume * kGravity).epsilon(0.015));
  CHECK(dry.reaction == Approx(kDensity * volume * kGravity).epsilon(0.015));
  CHECK(wet.reaction / dry.reaction == Approx(wet_density / kDensity).epsilon(1e-3));
  INFO("sigma_yy error " << wet.errors.vertical << " wet, " << dry.errors.vertical
                         << " dry (of rho g H)");
  CHECK(wet.errors.vertical < 0.03);
  CHECK(dry.errors.vertical < 0.03);
}
