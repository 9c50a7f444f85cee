// The flowing air phase of the seepage stage ([hydraulics] air = "flowing",
// sph/terms/seepage_air.cpp) on coarse lattices, each against an expectation computed here from
// its closed form, not by the stage:
// 1. a closed box with the liquid held still keeps its air mass, and its pressure tends to the
//    one uniform value Boyle's law gives for that mass in that pore air volume;
// 2. a column closed at the bottom and open to the atmosphere on its top wall relaxes a small
//    air overpressure as the linear diffusion dp/dt = D d2p/dy2, D = kappa_a P / (rho_a g n (1 -
//    S_r)) (Eqs 6.36, 6.41-6.42 with S_r fixed), whose solution is the cosine series of a
//    closed end and a held end (Carslaw & Jaeger, Conduction of Heat in Solids, §3.3);
// 3. with a very large air permeability the infiltration column of thesis §6.4.1 (Table 6.1)
//    gives the liquid pressures of the atmospheric (passive) air;
// 4. air trapped under a saturated top in a column closed at its sides and bottom is compressed
//    by the water that soaks in, which stops when Boyle's law p_abs0 V_air0 = p_abs V_air meets
//    the retention curve at the new suction; the water comes in more slowly than with
//    atmospheric air.
// And the infiltration-column and embankment scenes with flowing air: the keys refused before any
// work, the air balanced, a stopped run that resumes to the same history, two threads that give
// the same bytes as one.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>

#include "scene_test_support.hpp"
#include "sph/scenes/soil_domain.hpp"
#include "sph/terms/seepage.hpp"

using namespace shearband;
using namespace shearband::sph;
using terms::AirPhase;
using terms::HydraulicMaterial;
using terms::Seepage;
using terms::SeepageParameters;
using terms::WallHydraulics;

namespace {

constexpr double kAtmosphere = 101325.0;

// Soil particles in a box of lattice walls; `top` adds a top wall held at `top_pressure`
// (prescribed: open to the atmosphere for the air), otherwise the top is open.
struct Column {
  Particles<2> particles;
  std::vector<Wall<2>> walls;
  std::vector<WallHydraulics> conditions;
  NeighbourSearch<2> search;
  Kernel kernel;
};

enum class Top { closed_wall, prescribed_wall, open };

Column column(int columns, int rows, double dx, Top top, double top_pressure = 0.0) {
  const double w = columns * dx, h = rows * dx;
  scenes::SoilDomain domain;
  domain.regions.push_back(geometry::Polygon{{{0.0, 0.0}, {w, 0.0}, {w, h}, {0.0, h}}, 0});
  domain.initial_stress = scenes::InitialStress::none;
  geometry::WallPolyline container, cover;
  container.points = {{0.0, h}, {0.0, 0.0}, {w, 0.0}, {w, h}};
  cover.points = {{w, h}, {0.0, h}};
  domain.walls = {container};
  if (top != Top::open) domain.walls.push_back(cover);
  scenes::DomainParticles built = scenes::build_domain(domain, dx, 1.2 * dx, 2000.0, 9.81, false);
  Column c;
  c.conditions.resize(built.walls.size());
  for (std::size_t e = 0; e < built.walls.size(); ++e) {
    if (built.wall_polyline[e] == 1 && top == Top::prescribed_wall) {
      c.conditions[e] = {terms::HydraulicWall::prescribed, top_pressure};
    }
  }
  c.particles = std::move(built.particles);
  c.walls = std::move(built.walls);
  c.kernel = Kernel{KernelType::cubic_spline, 2, 1.2 * dx};
  c.search.configure(c.kernel.support(), 0.3 * c.kernel.h);
  c.search.update(c.particles.position, c.particles.soil_count);
  return c;
}

// The linear curve S_r = 1 - a_s s (Eq 6.77) with constant permeabilities.
HydraulicMaterial linear_medium(double liquid, double air) {
  HydraulicMaterial material;
  material.retention.law = RetentionCurve::Law::linear;
  material.retention.linear.slope = 1e-6;
  material.permeability.law = Permeability::Law::constant;
  material.permeability.liquid = liquid;
  material.permeability.air = air;
  material.porosity = 0.3;
  return material;
}

SeepageParameters flowing(double tolerance = 1e-10) {
  SeepageParameters p;
  p.air = AirPhase::flowing;
  p.air_tolerance = tolerance;
  return p;
}

double volume_of(const Particles<2>& particles, std::size_t i) {
  return particles.mass[i] / particles.density[i];
}

}  // namespace

TEST_CASE("seepage air: a closed box keeps its air and settles at Boyle's pressure",
          "[sph][seepage][air]") {
  const double dx = 0.05;
  Column box = column(10, 10, dx, Top::closed_wall);
  const std::size_t soil = box.particles.soil_count;
  // No liquid flow (kappa_l = 0): S_r stays each particle's own, and only the air moves.
  const HydraulicMaterial material = linear_medium(0.0, 1e-3);
  const double liquid = -300e3;
  std::vector<double> air(soil);
  for (std::size_t i = 0; i < soil; ++i) {
    const auto& r = box.particles.position[i];
    air[i] = 5e3 + 20e3 * r.x() / 0.5 - 10e3 * std::pow(r.y() / 0.5, 2);
  }
  // Boyle from the initial state: the air mass over p_atm/rho_a is sum V n (1 - S_r) P, and the
  // same mass fills the same pore air volume at one uniform P.
  double mass = 0.0, pores = 0.0;
  for (std::size_t i = 0; i < soil; ++i) {
    const double saturation = 1.0 - 1e-6 * (air[i] - liquid);
    const double share = volume_of(box.particles, i) * 0.3 * (1.0 - saturation);
    mass += share * (kAtmosphere + air[i]);
    pores += share;
  }
  const double boyle = mass / pores - kAtmosphere;

  Seepage<2> seepage(material, flowing(), std::vector<double>(soil, liquid), box.conditions);
  seepage.set_initial_air_pressure(air);
  seepage.setup(box.particles, box.walls, box.search, box.kernel);
  const double initial = seepage.air_content();
  CHECK(initial == Approx(mass).epsilon(1e-14));
  // D = 8.5e-5 m2/(Pa s) x 1.1e5 Pa / 0.09 ~ 100 m2/s over 0.5 m: 2.5 ms; 20 steps of 10 ms.
  for (int step = 0; step < 20; ++step) seepage.advance(0.01);
  CHECK(std::abs(seepage.air_content() - initial) / initial < 1e-9);
  CHECK(seepage.air_inflow() == 0.0);
  double spread = 0.0, suction_drift = 0.0;
  for (std::size_t i = 0; i < soil; ++i) {
    spread = std::max(spread, std::abs(seepage.air_pressure()[i] - boyle));
    suction_drift = std::max(suction_drift, std::abs(seepage.suction(i) - (air[i] - liquid)));
  }
  CHECK(spread < 1e-3);         // Pa, of pressures of 1e5: the solver's 1e-10
  CHECK(suction_drift < 1e-6);  // p_l follows p_a: the liquid content is untouched
  CHECK(seepage.air_iterations() > 0);
}

TEST_CASE("seepage air: an overpressure leaves a column as Fourier's series says",
          "[sph][seepage][air]") {
  const double dx = 0.025, height = 1.0;
  const int rows = 40;
  const double liquid = -500e3;  // S_r = 0.5 on the linear curve
  Column strip = column(6, rows, dx, Top::prescribed_wall, liquid);
  const std::size_t soil = strip.particles.soil_count;
  const HydraulicMaterial material = linear_medium(0.0, 1e-3);
  const double overpressure = 100.0;  // Pa: 1e-3 of P, so D is constant to 1e-3
  const double diffusivity =
      1e-3 / (1.204 * 9.81) * kAtmosphere / (material.porosity * (1.0 - 0.5));
  const double reference = height * height / diffusivity;  // 17.5 ms
  auto series = [&](double y, double time) {               // y above the closed bottom
    double sum = 0.0;
    for (int k = 0; k < 200; ++k) {
      const double lambda = (2 * k + 1) * M_PI / (2.0 * height);
      sum += 4.0 / M_PI * (k % 2 ? -1.0 : 1.0) / (2 * k + 1) * std::cos(lambda * y) *
             std::exp(-lambda * lambda * diffusivity * time);
    }
    return overpressure * sum;
  };
  Seepage<2> seepage(material, flowing(), std::vector<double>(soil, liquid), strip.conditions);
  seepage.set_initial_air_pressure(std::vector<double>(soil, overpressure));
  seepage.setup(strip.particles, strip.walls, strip.search, strip.kernel);
  const double dt = reference / 500.0;
  int taken = 0;
  for (const int steps : {50, 200}) {  // T_v = D t / H^2 = 0.1 and 0.4
    for (; taken < steps; ++taken) seepage.advance(dt);
    const double time = taken * dt;
    double error = 0.0;
    for (std::size_t i = 0; i < soil; ++i) {
      const double y = strip.particles.position[i].y();
      error = std::max(error, std::abs(seepage.air_pressure()[i] - series(y, time)));
    }
    // dx = H/40 and dt = H^2/(500 D): the lattice Laplacian of Eq 6.65 and backward Euler
    // (first order: 0.3 % of the first mode at T_v = 0.4) stay within 1 % of the overpressure.
    CAPTURE(time / reference, error);
    CHECK(error < 0.01 * overpressure);
  }
}

TEST_CASE("seepage air: a very permeable air phase gives the atmospheric infiltration",
          "[sph][seepage][air]") {
  // The infiltration column of Table 6.1 at dx = 50 mm: 500 kPa of suction, zero at the top.
  const double dx = 0.05;
  const std::size_t steps = 1000;  // T_v = 0.17
  std::vector<double> atmospheric, flowing_liquid, flowing_air;
  for (const bool air : {false, true}) {
    Column c = column(6, 20, dx, Top::prescribed_wall, 0.0);
    const std::size_t soil = c.particles.soil_count;
    HydraulicMaterial material = linear_medium(5e-7, 10.0);
    material.liquid_bulk_modulus = 80e6;
    SeepageParameters parameters = air ? flowing() : SeepageParameters{};
    Seepage<2> seepage(material, parameters, std::vector<double>(soil, -500e3), c.conditions);
    seepage.setup(c.particles, c.walls, c.search, c.kernel);
    const double dt = seepage.stable_time_step();
    for (std::size_t k = 0; k < steps; ++k) seepage.advance(dt);
    (air ? flowing_liquid : atmospheric) = seepage.pressure();
    if (air) flowing_air = seepage.air_pressure();
  }
  double difference = 0.0, air = 0.0;
  for (std::size_t i = 0; i < atmospheric.size(); ++i) {
    difference = std::max(difference, std::abs(flowing_liquid[i] - atmospheric[i]));
    air = std::max(air, std::abs(flowing_air[i]));
  }
  CAPTURE(difference, air);
  // kappa_a = 10 m/s: the air squeezed out by a step's water leaves within the step through the
  // top, over a column whose air diffusivity is 1e11 times the liquid's, so p_a stays within a
  // tenth of a pascal of the atmosphere and the liquid pressures, over a range of 500 kPa, within
  // as much of the atmospheric run's (measured: 1.2e-3 Pa and 1.8e-3 Pa).
  CHECK(air < 0.1);
  CHECK(difference < 0.1);
}

namespace {
// Van Genuchten retention and permeability (Eqs 6.55-6.57: kappa_a = 0 at saturation), n = 2,
// porosity 0.3 and a liquid of bulk modulus 1 MPa, with the retention parameter alpha (1/Pa).
HydraulicMaterial van_genuchten_material(double alpha) {
  HydraulicMaterial material;
  material.retention.law = RetentionCurve::Law::van_genuchten;
  material.retention.van_genuchten.alpha = alpha;
  material.retention.van_genuchten.n = 2.0;
  material.permeability.law = Permeability::Law::van_genuchten;
  material.permeability.liquid = 1e-6;
  material.permeability.air = 1e-3;
  material.porosity = 0.3;
  material.liquid_bulk_modulus = 1e6;
  return material;
}
// Boyle's law for air trapped at uniform pressure while the suction falls from s0 to s (p_l = 0,
// p_a = s): p_atm (1 - S_r(s0)) = (p_atm + s) (1 - S_r(s)), solved by bisection on [0, s0].
template <class Saturation>
double boyle_suction(const Saturation& saturation, double initial_suction) {
  const double before = kAtmosphere * (1.0 - saturation(initial_suction));
  double low = 0.0, high = initial_suction;
  for (int k = 0; k < 200; ++k) {
    const double middle = 0.5 * (low + high);
    ((kAtmosphere + middle) * (1.0 - saturation(middle)) > before ? high : low) = middle;
  }
  return 0.5 * (low + high);
}
}  // namespace

TEST_CASE("seepage air: trapped air holds the water back by Boyle's law", "[sph][seepage][air]") {
  const double dx = 0.02;
  const int columns = 4, rows = 10;
  // A compressible liquid (1 MPa) keeps the explicit step of a saturated particle of the
  // atmospheric run (storage n / K_l) near the unsaturated ones'; the closed form counts it in
  // the liquid content S_r exp(-s / K_l).
  const HydraulicMaterial material = van_genuchten_material(1e-4);
  const double initial_suction = 20e3;
  auto saturation = [](double s) { return 1.0 / std::sqrt(1.0 + std::pow(1e-4 * s, 2.0)); };
  auto content = [&](double s) {  // the liquid per pore volume, S_r exp(-s / K_l)
    return saturation(s) * std::exp(-s / material.liquid_bulk_modulus);
  };

  std::vector<double> water(2), early(2);
  double air_start = 0.0, air_end = 0.0, air_inflow = 0.0, spread = 0.0, trapped = 0.0;
  double free_volume = 0.0;
  std::vector<double> late_air;
  for (const bool air : {false, true}) {
    Column c = column(columns, rows, dx, Top::open);
    const std::size_t soil = c.particles.soil_count;
    Seepage<2> seepage(material, air ? flowing() : SeepageParameters{},
                       std::vector<double>(soil, -initial_suction), c.conditions);
    free_volume = 0.0;
    for (std::size_t i = 0; i < soil; ++i) {
      // The top row held saturated (s = 0): for the air it is at the atmosphere but sealed,
      // kappa_a(S_e = 1) = 0.
      if (c.particles.position[i].y() > (rows - 1) * dx) {
        seepage.prescribe(i, 0.0);
      } else {
        free_volume += volume_of(c.particles, i);
      }
    }
    seepage.setup(c.particles, c.walls, c.search, c.kernel);
    const double start = seepage.water_volume();
    if (air) air_start = seepage.air_content();
    const double dt = seepage.stable_time_step();
    for (int k = 0; k < 1500; ++k) {
      seepage.advance(dt);
      if (k == 49) early[air] = seepage.water_volume() - start;
    }
    water[air] = seepage.water_volume() - start;
    if (air) {
      air_end = seepage.air_content();
      air_inflow = seepage.air_inflow();
      late_air = seepage.air_pressure();
      double low = 1e300, high = -1e300;
      for (std::size_t i = 0; i < soil; ++i) {
        if (!std::isnan(seepage.held()[i])) continue;
        low = std::min(low, seepage.air_pressure()[i]);
        high = std::max(high, seepage.air_pressure()[i]);
        trapped = seepage.air_pressure()[i];
      }
      spread = high - low;
    }
  }
  // Boyle at late time: p_l = 0 everywhere (no gravity), p_a = p uniform, s = p:
  // p_atm (1 - S_r(s0)) = (p_atm + p) (1 - S_r(p)), by bisection.
  const double boyle = boyle_suction(saturation, initial_suction);
  const double expected =
      free_volume * material.porosity * (content(boyle) - content(initial_suction));
  CAPTURE(boyle, trapped, spread, water[1], expected, water[0], early[0], early[1]);
  CHECK(boyle > 15e3);  // the closed form's own root: about 16 kPa of 20
  CHECK(std::abs(air_end - air_start - air_inflow) / air_start < 1e-12);
  CHECK(air_inflow == 0.0);  // the saturated top lets no air through
  CHECK(spread < 1.0);       // Pa: the trapped air is at one pressure
  // 1500 steps (14 h): late enough for the last of the transient to be far below the 1e-3
  // allowed (measured: the pressure within 1.3e-10 of the closed form, the water within 1e-9).
  CHECK(trapped == Approx(boyle).epsilon(1e-3));
  CHECK(water[1] == Approx(expected).epsilon(1e-3));
  CHECK(early[1] < 0.9 * early[0]);  // slower than with the air let out
  CHECK(water[1] < 0.5 * water[0]);
}

TEST_CASE("seepage air: a one-particle pocket on a steep curve needs a shorter liquid step",
          "[sph][seepage][air]") {
  // The limit docs/sph.md (Flowing air) states: the explicit liquid step does not see the
  // stiffness of trapped air, P dS_r/ds / (1 - S_r) = 120 here, so one particle's air under a
  // saturated one overshoots at the default factor and fails loudly; a factor of 0.01 settles on
  // Boyle's pressure (the closed form as in the trapped-air test).
  const double dx = 0.02;
  const HydraulicMaterial material = van_genuchten_material(1e-3);
  const double initial_suction = 2e3;
  auto saturation = [](double s) { return 1.0 / std::sqrt(1.0 + std::pow(1e-3 * s, 2.0)); };
  const double boyle = boyle_suction(saturation, initial_suction);
  for (const double factor : {0.5, 0.01}) {
    Column c = column(1, 2, dx, Top::open);
    SeepageParameters parameters = flowing();
    parameters.stability_factor = factor;
    Seepage<2> seepage(material, parameters, std::vector<double>(2, -initial_suction),
                       c.conditions);
    std::size_t pocket = 0;
    for (std::size_t i = 0; i < 2; ++i) {
      if (c.particles.position[i].y() > dx) {
        seepage.prescribe(i, 0.0);
      } else {
        pocket = i;
      }
    }
    seepage.setup(c.particles, c.walls, c.search, c.kernel);
    const double dt = seepage.stable_time_step();
    auto run = [&] {
      for (int k = 0; k < 1500; ++k) seepage.advance(dt);
    };
    if (factor == 0.5) {
      CHECK_THROWS_WITH(run(), Catch::Contains("stability_factor"));
    } else {
      run();
      CHECK(seepage.air_pressure()[pocket] == Approx(boyle).epsilon(1e-3));
    }
  }
}

namespace {
const std::string kColumnExample =
    std::string(SHEARBAND_SOURCE_DIR) + "/examples/sph/infiltration-column.toml";
const std::vector<std::string> kFlowingColumn = {
    "sph.spacing=0.05",        "geometry.width=0.3",
    "output.frames=0",         "output.plots=false",
    "loading.time_factor=0.1", "loading.profile_time_factors=[0.01, 0.1]",
    "hydraulics.air=flowing",  "material.air_permeability=1e-3"};
// A run stopped after `stop_after` steps and resumed gives the straight run's history bytes,
// its final air content and its solver iterations.
void check_stop_and_resume(const std::string& example, const std::vector<std::string>& overrides,
                           const nlohmann::json& straight_summary, const std::string& straight,
                           const std::string& name, long stop_after) {
  const std::string stopped = testing::output_folder(name);
  std::filesystem::remove_all(stopped);
  sph::RunOptions options;
  options.directory = stopped;
  options.stop_after_steps = stop_after;
  CHECK(testing::run_file(example, overrides, options)["status"] == "interrupted");
  options.stop_after_steps = 0;
  options.resume = stopped;
  const nlohmann::json resumed = testing::run_file(example, overrides, options);
  CHECK(resumed["status"] == "finished");
  CHECK(testing::contents(stopped + "/history.csv") ==
        testing::contents(straight + "/history.csv"));
  CHECK(resumed["air_content_end"] == straight_summary["air_content_end"]);
  CHECK(resumed["air_iterations"] == straight_summary["air_iterations"]);
}
}  // namespace

TEST_CASE("seepage air: the infiltration column with flowing air, its keys and its resume",
          "[sph][seepage][air][scene]") {
  sph::RunOptions options;
  options.directory = testing::output_folder("air_bad");
  auto with = [&](std::vector<std::string> overrides, const std::string& extra) {
    overrides.push_back(extra);
    return overrides;
  };
  CHECK_THROWS_WITH(testing::run_file(kColumnExample, {"hydraulics.air=windy"}, options),
                    Catch::Contains("air"));
  CHECK_THROWS_WITH(testing::run_file(kColumnExample, {"hydraulics.air_tolerance=1e-8"}, options),
                    Catch::Contains("air_tolerance"));
  CHECK_THROWS_WITH(testing::run_file(kColumnExample, {"material.air_permeability=1e-3"}, options),
                    Catch::Contains("air_permeability"));
  CHECK_THROWS_WITH(testing::run_file(kColumnExample,
                                      with(kFlowingColumn, "hydraulics.air_tolerance=0"), options),
                    Catch::Contains("air_tolerance"));
  CHECK_THROWS_WITH(
      testing::run_file(kColumnExample, with(kFlowingColumn, "hydraulics.atmospheric_pressure=-1"),
                        options),
      Catch::Contains("atmospheric_pressure"));
  CHECK_THROWS_WITH(
      testing::run_file(kColumnExample, with(kFlowingColumn, "hydraulics.air_pressure=-2e5"),
                        options),
      Catch::Contains("air_pressure"));
  CHECK_THROWS_WITH(
      testing::run_file(kColumnExample, with(kFlowingColumn, "material.air_density=0"), options),
      Catch::Contains("air_density"));

  const std::string straight = testing::output_folder("air_column");
  std::filesystem::remove_all(straight);
  options = {};
  options.directory = straight;
  const nlohmann::json first = testing::run_file(kColumnExample, kFlowingColumn, options);
  CHECK(first["status"] == "finished");
  CHECK(first["max_suction_error"].get<double>() < 0.03);  // as with atmospheric air
  CHECK(std::abs(first["air_balance_error"].get<double>()) < 1e-9);
  CHECK(first["air_iterations"].get<long>() > 0);
  check_stop_and_resume(kColumnExample, kFlowingColumn, first, straight, "air_column_stopped",
                        first["steps"].get<long>() / 2 + 3);

  // Two threads: the solver's sums run in one order, so the same bytes.
  const std::string two = testing::output_folder("air_column_threads");
  std::filesystem::remove_all(two);
  options = {};
  options.directory = two;
  std::vector<std::string> threaded = kFlowingColumn;
  threaded.push_back("run.threads=2");
  CHECK(testing::run_file(kColumnExample, threaded, options)["status"] == "finished");
  CHECK(testing::contents(two + "/history.csv") == testing::contents(straight + "/history.csv"));
}

TEST_CASE("seepage air: the embankment with flowing air keeps its air and resumes",
          "[sph][seepage][air][scene]") {
  const std::string example =
      std::string(SHEARBAND_SOURCE_DIR) + "/examples/sph/embankment-infiltration.toml";
  // Eq 6.85 with the thesis' A_a and b_a; the faces are vented, the floor and the side closed.
  const std::vector<std::string> overrides = {
      "output.frames=0", "output.plots=false", "loading.runout_duration=0.0", "sph.spacing=0.04",
      "loading.duration=60", "output.suction_times=[0.0, 60.0]", "hydraulics.air=flowing",
      "material.air_permeability_coefficient=0.1226", "material.air_permeability_rate=9.814",
      // Shorter relaxation windows (the skeleton's settling is not what is tested here).
      "hydraulics.relaxation_minimum_steps=500"};
  sph::RunOptions options;
  const std::string straight = testing::output_folder("air_embankment");
  std::filesystem::remove_all(straight);
  options.directory = straight;
  const nlohmann::json first = testing::run_file(example, overrides, options);
  INFO(first.dump());
  REQUIRE(first["status"] == "finished");
  const double initial = first["air_content_initial"].get<double>();
  // The air the rain's water pushes out leaves through the vents, and the balance closes.
  CHECK(first["air_inflow"].get<double>() < 0.0);
  CHECK(std::abs(first["air_content_end"].get<double>() - initial -
                 first["air_inflow"].get<double>()) /
            initial <
        1e-9);
  check_stop_and_resume(example, overrides, first, straight, "air_embankment_stopped",
                        first["steps"].get<long>() / 2 + 1);
}
