// Scenes under gravity (issue 17) at coarse resolution: the geostatic stress of a damped soil
// column, and the column collapse's mass, energy and qualitative deposit.
#include <Eigen/SVD>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>

#include "config/config.hpp"
#include "models/model_factory.hpp"
#include "scene_test_support.hpp"
#include "sph/analysis/geostatic_stress.hpp"
#include "sph/geometry/presets.hpp"
#include "sph/scene.hpp"
#include "sph/scenes/gravity_scene_support.hpp"

using namespace shearband;
using namespace shearband::sph;
using geometry::Point;
using geometry::WallMode;

namespace {

std::unique_ptr<Model> model_from(const std::string& text) {
  Config config = Config::from_string(text, "material.toml");
  ConfigSection material = config.section("material");
  ConfigSection integration = config.section_or_empty("integration");
  return make_model(material, integration);
}

PhysicsSettings gravity_settings(double spacing, double density) {
  PhysicsSettings settings;
  settings.spacing = spacing;
  settings.density = density;
  settings.courant = 0.2;
  settings.gravity.enabled = true;
  return settings;
}

struct GeostaticResult {
  double vertical_error = 0.0, lateral_error = 0.0;  // largest relative, rows below `skip`
  double kinetic_ratio = 0.0;                        // final / peak kinetic energy
  double base_reaction = 0.0, weight = 0.0;          // N per unit thickness
};

// A laterally confined elastic column brought to rest under gravity by the velocity damping of
// Eq 4.9 (xi = 0.1), from the given initial stress. Compared per row below `skip` of the
// surface with the weight of the soil above the row's initial centre, sigma_yy = -rho0 g (H -
// y0) (the mass above a particle is fixed, whatever the compression), and with the lateral
// stress of plane-strain confinement, nu / (1 - nu) sigma_yy.
GeostaticResult settle_column(scenes::InitialStress initial, double skip) {
  const double density = 2000.0, gravity = 9.81, dx = 0.05, width = 0.5, height = 1.0;
  const double poisson = 0.3;
  const auto model = model_from("[material]\nmodel = \"linear-elastic\"\nE = 10.0e6\nnu = 0.3\n");
  PhysicsSettings settings = gravity_settings(dx, density);
  settings.damping.enabled = true;
  scenes::SoilDomain domain = testing::confined_column(width, height);
  domain.initial_stress = initial;
  domain.earth_pressure_coefficient = analysis::elastic_earth_pressure_coefficient(poisson);
  auto engine = scenes::make_gravity_engine(
      settings, *model,
      scenes::build_domain(domain, dx, settings.smoothing_ratio * dx, density, gravity, false));
  const auto& particles = engine->particles();
  const std::vector<Point> initial_positions(particles.position.begin(),
                                             particles.position.begin() + particles.soil_count);
  GeostaticResult result;
  double peak = 0.0;
  while (engine->time() < 1.0) {
    engine->step();
    peak = std::max(peak, engine->kinetic_energy());
  }
  result.kinetic_ratio = peak > 0.0 ? engine->kinetic_energy() / peak : 0.0;
  std::map<long, Vector6> sums;
  std::map<long, int> counts;
  for (std::size_t i = 0; i < particles.soil_count; ++i) {
    const long row = std::lround(initial_positions[i].y() / dx - 0.5);
    sums.emplace(row, Vector6::Zero()).first->second +=
        components_from_mandel(particles.state[i].stress);
    ++counts[row];
  }
  const double k0 = domain.earth_pressure_coefficient;
  for (const auto& [row, sum] : sums) {
    const double y0 = (row + 0.5) * dx;
    if (height - y0 < skip) continue;
    const double expected = -density * gravity * (height - y0);
    const Vector6 mean = sum / counts[row];
    result.vertical_error = std::max(result.vertical_error, std::abs(mean(1) / expected - 1.0));
    result.lateral_error =
        std::max(result.lateral_error, std::abs(mean(0) / (k0 * expected) - 1.0));
  }
  for (const auto& wall : engine->walls()) {
    if (wall.axis == 1 && wall.side > 0.0) result.base_reaction -= wall.reaction.y();
  }
  result.weight = density * particles.soil_count * dx * dx * gravity;
  return result;
}

}  // namespace

TEST_CASE("geostatic start: a K0 column stays at rho g depth under gravity with damping") {
  // Two kernel supports (4.8 dx) below the surface, where the free surface no longer
  // truncates the kernel of the particle or of its neighbours. Measured: 0.75 % at the worst
  // of those rows, 1.2 % and 1.7 % at 3.5 and 2.5 dx depth.
  const GeostaticResult result = settle_column(scenes::InitialStress::k0, 4.8 * 0.05);
  INFO("sigma_yy error " << result.vertical_error << ", sigma_xx error " << result.lateral_error);
  CHECK(result.vertical_error < 0.01);
  CHECK(result.lateral_error < 0.01);
  // The floor carries the whole weight at rest.
  CHECK(result.base_reaction == Approx(result.weight).epsilon(0.01));
}

TEST_CASE("geostatic column: damped gravity loading from zero stress reaches rho g depth") {
  // Gravity switched on at once on an unstressed column: the damped motion comes to rest
  // (kinetic energy 1e-6 of its peak) with the floor carrying the weight; the stresses are
  // within 3 % of the closed form (measured 2.5 % at most, the near-surface rows lowest).
  const GeostaticResult result = settle_column(scenes::InitialStress::none, 4.8 * 0.05);
  INFO("sigma_yy error " << result.vertical_error << ", sigma_xx error " << result.lateral_error);
  CHECK(result.kinetic_ratio < 1e-6);
  CHECK(result.vertical_error < 0.03);
  CHECK(result.lateral_error < 0.03);
  CHECK(result.base_reaction == Approx(result.weight).epsilon(0.01));
}

namespace {
// A strip `rows` particles thick and 10 long on a frictional floor (mu), launched along it at v0,
// from zero stress; the distance its mean position slides before it stops (the floor is long
// enough that it never reaches an end).
double sliding_distance(const std::string& material, int rows, double mu, double v0) {
  const double density = 2000.0, dx = 0.01, length = 0.1;
  const auto model = model_from(material);
  PhysicsSettings settings = gravity_settings(dx, density);
  settings.kernel_correction.enabled = false;
  scenes::SoilDomain domain;
  const double x0 = 0.05, height = rows * dx;
  domain.regions.push_back(
      {{Point(x0, 0), Point(x0 + length, 0), Point(x0 + length, height), Point(x0, height)}, 0});
  domain.walls.push_back({{Point(0, 0), Point(1.0, 0)}, WallMode::frictional, mu, false, "floor"});
  domain.initial_stress = scenes::InitialStress::none;
  auto engine = scenes::make_gravity_engine(
      settings, *model,
      scenes::build_domain(domain, dx, settings.smoothing_ratio * dx, density, 9.81, false));
  const std::size_t soil = engine->particles().soil_count;
  for (std::size_t i = 0; i < soil; ++i) engine->soil_velocity()[i] = Point(v0, 0.0);
  const auto mean = [&](auto field) {
    double sum = 0.0;
    for (std::size_t i = 0; i < soil; ++i) sum += field(i);
    return sum / double(soil);
  };
  const auto mean_x = [&] {
    return mean([&](std::size_t i) { return engine->particles().position[i].x(); });
  };
  const double start = mean_x();
  while (engine->time() < 4.0 * v0 / (mu * 9.81)) {
    engine->step();
    if (mean([&](std::size_t i) { return engine->particles().velocity[i].x(); }) <= 0.0) break;
  }
  return mean_x() - start;
}
}  // namespace

TEST_CASE("floor friction: a stress-free particle on the floor stops as a Coulomb block") {
  // Coulomb friction needs the normal force, which for a particle resting on the floor is its
  // weight whatever its stress. A Mohr-Coulomb (c = 0) row one particle thick, launched at
  // v0 = 0.5 m/s from zero stress on a floor of mu = 0.3, must stop after v0^2 / (2 mu g) =
  // 42.5 mm as a block sliding on a rough plane does. Reading the bound from the particle's own
  // stress alone, it slid without friction (its stress stays at the cohesionless apex).
  const std::string sand =
      "[material]\nmodel = \"mohr-coulomb\"\nE = 5.0e6\nnu = 0.3\ncohesion = 0.0\n"
      "friction_angle = 30.0\ndilation_angle = 0.0\n";
  const double mu = 0.3, v0 = 0.5, block = v0 * v0 / (2.0 * mu * 9.81);
  const double row = sliding_distance(sand, 1, mu, v0);
  INFO("one row slid " << row << " m, block " << block << " m");
  CHECK(row == Approx(block).epsilon(0.1));
}

namespace {
const std::string kColumnExample =
    std::string(SHEARBAND_SOURCE_DIR) + "/examples/sph/column-collapse.toml";

// The column-collapse scene of the example (Bui et al. 2008 material: phi = 19.8 deg, c = 0,
// rho = 2650 kg/m3, E = 0.84 MPa, nu = 0.3; floor friction tan(phi), K0 = nu / (1 - nu), plain
// SPH gradients: with the kernel correction a particle at the toe, two rows above the floor, is
// shot out, docs/slopes.md) with `overrides`, into a folder of its own.
nlohmann::json collapse(const std::string& name, std::vector<std::string> overrides) {
  sph::RunOptions options;
  options.directory = testing::output_folder(name);
  std::filesystem::remove_all(options.directory);
  overrides.insert(overrides.end(), {"output.frames=0", "output.plots=false"});
  return testing::run_file(kColumnExample, overrides, options);
}
}  // namespace

TEST_CASE("column collapse at coarse resolution: mass, energy and the deposit of a = 0.5") {
  // The Bui et al. (2008) column (0.2 m x 0.1 m) at dx = 10 mm (200 particles), 0.6 s.
  const double density = 2650.0, dx = 0.01, width = 0.2;
  const nlohmann::json result =
      collapse("gravity_column_low", {"sph.spacing=0.01", "loading.duration=0.6"});
  REQUIRE(result["status"] == "finished");
  // Mass: every particle stays soil and keeps its mass; the lattice fills the column exactly.
  CHECK(result["final_mass"].get<double>() == Approx(density * 0.2 * 0.1).epsilon(1e-12));
  CHECK(result["initial_mass"] == result["final_mass"]);
  CHECK(result["deposit_particles"].get<long>() + result["ejected_particles"].get<long>() == 200);
  // Energy: kinetic + potential + stress work can only fall (no damping; viscosity, plastic
  // flow and the floor dissipate); allow 0.1 % of the potential energy released.
  const double released = result["released_potential_energy"].get<double>();
  const double runout = result["runout"].get<double>();
  INFO("energy rise " << result["energy_rise"] << " J/m of " << released << " released; runout "
                      << runout << ", final height " << result["final_height"]);
  CHECK(released > 0.0);
  CHECK(result["energy_rise"].get<double>() < 1e-3 * released);
  // The deposit: at rest, spread beyond the gate towards +x, and for a = 0.5 < 0.65 its top
  // still at the initial height (Nguyen, Bui & Fukagawa; Lube et al. 2005: H_f = H0 below
  // a = 0.65-1.15).
  CHECK(result["final_kinetic_ratio"].get<double>() < 0.01);
  CHECK(result["runout_direction"] == "+x");
  CHECK(runout > 0.25 * width);
  CHECK(runout < 2.0 * width);
  CHECK(result["final_height"].get<double>() == Approx(0.1).margin(dx));
}

TEST_CASE("column collapse at coarse resolution: a taller column runs further and loses its top") {
  // The same material on a column 0.1 m wide and 0.2 m high (a = 2), dx = 10 mm (200 particles),
  // against the a = 0.5 column of Bui et al. (2008) at the same spacing. Every published law
  // has the normalised run-out grow with a (Lube et al. 2005: 1.2 a below a = 1.8, 1.9 a^(2/3)
  // above, 4.0 times the a = 0.5 value at a = 2 in the channel; Lajeunesse et al. 2005: 1.8 a)
  // and the top of a column above a = 1.15 collapse (Lube: H_f / L0 = a^0.4, H_f / H0 = 0.66 at
  // a = 2; Nguyen, Bui & Fukagawa: H0 / H_f = 1.42 a^(2/3), 0.44 at a = 2).
  const double dx = 0.01;
  const auto column = [&](const std::string& name, double width, double height) {
    return collapse(name, {"sph.spacing=0.01", "loading.duration=0.8",
                           "geometry.width=" + std::to_string(width),
                           "geometry.height=" + std::to_string(height), "geometry.tank_length=1.0",
                           "geometry.tank_height=" + std::to_string(1.2 * height)});
  };
  const nlohmann::json low = column("gravity_column_a05", 0.2, 0.1);
  const nlohmann::json tall = column("gravity_column_a2", 0.1, 0.2);
  REQUIRE(low["status"] == "finished");
  REQUIRE(tall["status"] == "finished");
  const double low_ratio = low["runout_ratio"].get<double>();
  const double tall_ratio = tall["runout_ratio"].get<double>();
  const double tall_height = tall["final_height"].get<double>();
  INFO("Delta L / L0: a = 0.5 " << low_ratio << ", a = 2 " << tall_ratio << "; H_f / H0 at a = 2 "
                                << tall_height / 0.2);
  CHECK(tall_ratio > 2.0 * low_ratio);
  CHECK(tall_height < 0.8 * 0.2);
  CHECK(tall_height > 0.3 * 0.2);
  CHECK(low["final_height"].get<double>() == Approx(0.1).margin(dx));
  // Energy: no growth in the violent collapse either (0.1 % of the potential energy released).
  CHECK(tall["energy_rise"].get<double>() < 1e-3 * tall["released_potential_energy"].get<double>());
  CHECK(tall["final_mass"] == tall["initial_mass"]);
}

namespace {
struct ColumnEngine {
  std::unique_ptr<Model> model;
  std::unique_ptr<Engine<2>> engine;
  double density = 0.0;
};

// The example's column at dx = 10 mm with the kernel correction on, built on the engine directly
// (a test can then watch every particle), after `overrides` ("key=value" words).
ColumnEngine corrected_column(const std::string& overrides = "") {
  Config config = Config::load(kColumnExample);
  config.apply_override("sph.spacing=0.01");
  config.apply_override("sph.kernel_correction=true");
  std::istringstream words(overrides);
  for (std::string word; words >> word;) config.apply_override(word);
  ConfigSection material = config.section("material");
  ConfigSection integration = config.section_or_empty("integration");
  ColumnEngine built;
  built.model = make_model(material, integration);
  built.density = material.number("density", Range::positive());
  ConfigSection section = config.section("sph");
  const PhysicsSettings physics = read_sph_physics(section, built.density, 2);
  const double dx = physics.spacing, h = physics.smoothing_ratio * dx;
  ConfigSection sizes = config.section("geometry");
  geometry::ColumnGeometry column{0.2, 0.1, sizes.number("tank_length", Range::positive()), 0.15};
  scenes::SoilDomain domain;
  domain.regions.push_back(geometry::column_polygon(column));
  const double mu = std::tan(19.8 * std::acos(-1.0) / 180.0);
  domain.walls = geometry::column_walls(column, WallMode::frictional, WallMode::free_slip, mu);
  domain.earth_pressure_coefficient = config.section_or_empty("loading").number_or(
      "earth_pressure_coefficient", analysis::elastic_earth_pressure_coefficient(0.3),
      Range::non_negative());
  built.engine = scenes::make_gravity_engine(
      physics, *built.model, scenes::build_domain(domain, dx, h, built.density, 9.81, false));
  return built;
}
}  // namespace

TEST_CASE("corrected column collapse at coarse resolution: the toe keeps its density") {
  // The Bui et al. (2008) column at dx = 10 mm with the kernel correction, 0.6 s. Its toe
  // particles spread into a thin stream. Under Eq 3.9 with the corrected gradient their density
  // fell linearly with their volumetric strain, through zero (-0.003 rho0 by 0.6 s with the floor
  // friction of this test's time; with the older floor bound the stream reached the end wall and
  // the run blew up at 0.50 s, docs/slopes.md, "The corrected collapse at the toe"). With -rho_i
  // times the corrected divergence the density decays exponentially with the volumetric strain:
  // measured 0.317 rho0 at the lowest.
  ColumnEngine column = corrected_column();
  auto& engine = *column.engine;
  const auto& particles = engine.particles();
  double lowest = 1.0, fastest = 0.0;
  while (engine.time() < 0.6) {
    engine.step();
    for (std::size_t i = 0; i < particles.soil_count; ++i) {
      lowest = std::min(lowest, particles.density[i] / column.density);
      fastest = std::max(fastest, particles.velocity[i].norm());
    }
    if (!(fastest < 3.0)) break;  // the collapse itself stays under 1.5 m/s
  }
  INFO("t = " << engine.time() << " s: lowest density " << lowest << " rho0, fastest particle "
              << fastest << " m/s");
  CHECK(engine.time() >= 0.6);
  CHECK(fastest < 3.0);
  CHECK(lowest > 0.2);
}

// The corrected collapse (kernel_correction = true) of the example at 10 mm, which blew up at
// the toe under Eq 3.9 with the corrected gradient (docs/slopes.md, "Kernel correction at the
// toe"): every step from 0.3 s the particle with the largest acceleration is followed; when a
// particle first moves faster than 3 m/s (the collapse itself stays under 1.5 m/s) the last 60
// steps of the particles involved are printed: position, speed, acceleration, density ratio, stress
// and the smallest singular value s of the moment M_i = sum_j V_j (r_j - r_i) (x) grad W_ij (brute
// force over soil and wall particles), with the smallest s among its neighbours. A record for
// docs/slopes.md, not a check. OVERRIDES="sph.courant=0.1 geometry.tank_length=1.2 ..." changes the
// example's keys.
TEST_CASE("corrected column collapse: the toe particle that leaves", "[.investigation]") {
  const char* overrides = std::getenv("OVERRIDES");
  ColumnEngine column = corrected_column(overrides != nullptr ? overrides : "");
  auto engine = std::move(column.engine);
  const double density = column.density;
  const auto& particles = engine->particles();
  const Kernel& kernel = engine->kernel();
  auto smallest_singular = [&](std::size_t i) {
    Eigen::Matrix2d moment = Eigen::Matrix2d::Zero();
    int count = 0;
    for (std::size_t j = 0; j < particles.size(); ++j) {
      const Eigen::Vector2d r = particles.position[j] - particles.position[i];
      const double distance = r.norm();
      if (j == i || distance >= kernel.support()) continue;
      const Eigen::Vector2d grad = kernel.derivative(distance) * r / distance;
      moment += particles.mass[j] / particles.density[j] * (r * grad.transpose());
      ++count;
    }
    return std::make_pair(Eigen::JacobiSVD<Eigen::Matrix2d>(moment).singularValues()[1], count);
  };
  auto line = [&](std::size_t i) {
    const auto [s, count] = smallest_singular(i);
    double neighbour_s = 1e9;
    std::size_t weakest = i;
    for (std::size_t j = 0; j < particles.soil_count; ++j) {
      if (j == i || (particles.position[j] - particles.position[i]).norm() >= kernel.support())
        continue;
      const double sj = smallest_singular(j).first;
      if (sj < neighbour_s) neighbour_s = sj, weakest = j;
    }
    const auto& sigma = particles.state[i].stress;
    std::ostringstream text;
    text << std::setprecision(5) << engine->time() << " i=" << i
         << " x=" << particles.position[i].x() << " y=" << particles.position[i].y()
         << " |v|=" << particles.velocity[i].norm() << " |a|=" << engine->acceleration()[i].norm()
         << " rho/rho0=" << particles.density[i] / density << " sxx=" << sigma(0)
         << " syy=" << sigma(1) << " sxy=" << sigma(5) / std::sqrt(2.0) << " s=" << s
         << " neighbours=" << count << " weakest neighbour " << weakest << " s=" << neighbour_s;
    return text.str();
  };
  std::map<std::size_t, std::vector<std::string>> records;
  std::vector<std::size_t> followed;
  double next_print = 0.0;
  while (engine->time() < 0.6) {
    engine->step();
    if (engine->time() >= next_print) {
      // The lowest density and the furthest soil particle: the front and its thinning.
      std::size_t thinnest = 0, furthest = 0;
      for (std::size_t i = 0; i < particles.soil_count; ++i) {
        if (particles.density[i] < particles.density[thinnest]) thinnest = i;
        if (particles.position[i].x() > particles.position[furthest].x()) furthest = i;
      }
      std::cout << std::setprecision(4) << "t=" << engine->time()
                << " lowest rho/rho0=" << particles.density[thinnest] / density << " (particle "
                << thinnest << " at " << particles.position[thinnest].transpose()
                << ", s=" << smallest_singular(thinnest).first
                << ") furthest x=" << particles.position[furthest].x() << " (particle " << furthest
                << ")\n";
      next_print += 0.02;
    }
    if (engine->time() < 0.3) continue;
    std::size_t top = 0, fastest = 0;
    for (std::size_t i = 0; i < particles.soil_count; ++i) {
      if (engine->acceleration()[i].norm() > engine->acceleration()[top].norm()) top = i;
      if (particles.velocity[i].norm() > particles.velocity[fastest].norm()) fastest = i;
    }
    if (engine->time() > 0.49) {
      for (std::size_t i : {top, fastest}) {
        auto& record = records[i];
        record.push_back(line(i));
        if (record.size() > 60) record.erase(record.begin());
      }
    }
    if (particles.velocity[fastest].norm() > 3.0) {
      for (const auto& [i, record] : records) {
        std::cout << "particle " << i << " (start row " << i / 20 << ", column " << i % 20 << ")\n";
        for (const auto& text : record) std::cout << "  " << text << '\n';
      }
      break;
    }
  }
  std::cout << "stopped at t = " << engine->time() << " after " << engine->steps() << " steps\n";
}
