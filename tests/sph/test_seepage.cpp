// The seepage stage (sph/terms/seepage.hpp) on coarse lattices, against closed forms: a linear
// (and a hydrostatic) potential is an exact steady state of Darcy flow; a Gaussian pulse in a
// uniform medium spreads with variance growing by 2 D t per direction (D = kappa / (gamma_w
// n a_s), the diffusivity of Eqs 6.78-6.79); closed boundaries keep the water; the volume change
// of the skeleton moves the pressure by the closed forms of a fixed liquid mass (compression
// raises p_l, by K_l / n |dV/V| when saturated, Biot with incompressible grains).
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>

#include "sph/scenes/soil_domain.hpp"
#include "sph/terms/seepage.hpp"

using namespace shearband;
using namespace shearband::sph;
using terms::HydraulicMaterial;
using terms::Seepage;
using terms::SeepageParameters;

namespace {

constexpr double kUnitWeight = 1000.0 * 9.81;

// The linear retention curve of Eq 6.77 with a constant permeability; K_l so large that the
// storage is n a_s alone (the medium of the closed forms).
HydraulicMaterial linear_medium(double bulk_modulus = 1e30) {
  HydraulicMaterial material;
  material.retention.law = RetentionCurve::Law::linear;
  material.retention.linear.slope = 1e-6;  // a_s (1/Pa)
  material.permeability.law = Permeability::Law::constant;
  material.permeability.liquid = 5e-7;  // m/s
  material.porosity = 0.3;
  material.liquid_bulk_modulus = bulk_modulus;
  return material;
}

// A square block of soil particles (no walls), side `count` dx, lower-left corner at 0.
struct Block {
  Particles<2> particles;
  NeighbourSearch<2> search;
  Kernel kernel;
  std::vector<Wall<2>> walls;
};

void finish(Block& block, double dx) {
  block.kernel = Kernel{KernelType::cubic_spline, 2, 1.2 * dx};
  block.search.configure(block.kernel.support(), 0.3 * block.kernel.h);
  block.search.update(block.particles.position, block.particles.soil_count);
}

Block lattice_block(int count, double dx) {
  Block block;
  for (int j = 0; j < count; ++j) {
    for (int i = 0; i < count; ++i) {
      block.particles.add(Eigen::Vector2d((i + 0.5) * dx, (j + 0.5) * dx), 2000.0 * dx * dx, 2000.0,
                          Vector6::Zero(), -1);
    }
  }
  finish(block, dx);
  return block;
}

// The same block inside impermeable walls (a closed box, virtual particles on the lattice).
Block walled_block(int count, double dx) {
  scenes::SoilDomain domain;
  const double side = count * dx;
  domain.regions.push_back(geometry::Polygon{{{0, 0}, {side, 0}, {side, side}, {0, side}}, 0});
  domain.initial_stress = scenes::InitialStress::none;
  geometry::WallPolyline box;
  box.points = {{0, side}, {0, 0}, {side, 0}, {side, side}, {0, side}};
  domain.walls = {box};
  scenes::DomainParticles built = scenes::build_domain(domain, dx, 1.2 * dx, 2000.0, 9.81, false);
  Block block;
  block.particles = std::move(built.particles);
  block.walls = std::move(built.walls);
  finish(block, dx);
  return block;
}

SeepageParameters parameters(bool gravity) {
  SeepageParameters p;
  p.elevation_head = gravity;
  return p;
}

}  // namespace

TEST_CASE("seepage: a linear and a hydrostatic potential stay steady in the interior",
          "[sph][seepage]") {
  const double dx = 0.05;
  const int count = 16;
  for (const bool gravity : {false, true}) {
    Block block = lattice_block(count, dx);
    const std::size_t soil = block.particles.soil_count;
    // p = p0 + gx x + gy y; with gravity the hydrostatic part -gamma_w y on top of a
    // horizontal gradient (the potential p + gamma_w y is then linear in x only).
    auto field = [&](const Eigen::Vector2d& r) {
      const double linear = -250e3 + 40e3 * r.x() - 25e3 * r.y();
      return gravity ? -250e3 + 40e3 * r.x() - kUnitWeight * r.y() : linear;
    };
    std::vector<double> initial(soil);
    for (std::size_t i = 0; i < soil; ++i) initial[i] = field(block.particles.position[i]);
    Seepage<2> seepage(linear_medium(2.15e9), parameters(gravity), initial, {});
    // The outer ring, a kernel support deep, is held at the field: the interior then has its
    // whole support and the linear field is its exact steady state.
    const double ring = block.kernel.support();
    std::vector<bool> interior(soil);
    for (std::size_t i = 0; i < soil; ++i) {
      const auto& r = block.particles.position[i];
      const double edge = std::min({r.x(), r.y(), count * dx - r.x(), count * dx - r.y()});
      interior[i] = edge > ring;
      if (!interior[i]) seepage.prescribe(i, initial[i]);
    }
    seepage.setup(block.particles, block.walls, block.search, block.kernel);
    const double dt = seepage.stable_time_step();
    for (int step = 0; step < 200; ++step) seepage.advance(dt);
    double drift = 0.0;
    int checked = 0;
    for (std::size_t i = 0; i < soil; ++i) {
      if (!interior[i]) continue;
      drift = std::max(drift, std::abs(seepage.pressure()[i] - initial[i]));
      ++checked;
    }
    CHECK(checked >= 64);
    // Round-off of sums of ~20 terms of size 1e5 Pa: far below 1e-10 of the 1e5 Pa range.
    CHECK(drift < 1e-5);
  }
}

TEST_CASE("seepage: a Gaussian pulse spreads at the diffusivity of Eq 6.79", "[sph][seepage]") {
  const double dx = 0.05;
  const int count = 40;
  Block block = lattice_block(count, dx);
  const std::size_t soil = block.particles.soil_count;
  const HydraulicMaterial material = linear_medium();
  const double diffusivity = material.permeability.liquid /
                             (kUnitWeight * material.porosity * material.retention.linear.slope);
  const Eigen::Vector2d centre(0.5 * count * dx, 0.5 * count * dx);
  const double base = -300e3, amplitude = 100e3, width = 3.0 * dx;
  std::vector<double> initial(soil);
  for (std::size_t i = 0; i < soil; ++i) {
    const double r2 = (block.particles.position[i] - centre).squaredNorm();
    initial[i] = base + amplitude * std::exp(-r2 / (2.0 * width * width));
  }
  Seepage<2> seepage(material, parameters(false), initial, {});
  seepage.setup(block.particles, block.walls, block.search, block.kernel);
  // Excess-pressure moments; the volumes are dx^2 each.
  auto moments = [&](double& mass, double& xx, double& yy) {
    mass = xx = yy = 0.0;
    for (std::size_t i = 0; i < soil; ++i) {
      const double excess = seepage.pressure()[i] - base;
      const Eigen::Vector2d d = block.particles.position[i] - centre;
      mass += excess;
      xx += excess * d.x() * d.x();
      yy += excess * d.y() * d.y();
    }
    xx /= mass;
    yy /= mass;
  };
  double mass0, xx0, yy0;
  moments(mass0, xx0, yy0);
  // Until the variance has doubled: sigma^2 grows by width^2 = 2 D t.
  const double duration = width * width / (2.0 * diffusivity);
  const double dt = seepage.stable_time_step();
  const int steps = static_cast<int>(std::ceil(duration / dt));
  for (int step = 0; step < steps; ++step) seepage.advance(duration / steps);
  double mass, xx, yy;
  moments(mass, xx, yy);
  const double expected = 2.0 * diffusivity * duration;
  CHECK(xx - xx0 == Approx(expected).epsilon(0.02));
  CHECK(yy - yy0 == Approx(expected).epsilon(0.02));
  // What is left is the lattice error of Eq 6.65 at h = 1.2 dx: the variance grows at D times
  // the lattice sum of -2 W'(r) x^2 / r over the neighbours of a particle (2 in the continuum;
  // 0.9908 x 2 for the cubic spline at this ratio), summed here straight from the kernel.
  double lattice = 0.0;
  for (int i = -4; i <= 4; ++i) {
    for (int j = -4; j <= 4; ++j) {
      const double r = std::hypot(i, j) * dx;
      if (r == 0.0 || r >= block.kernel.support()) continue;
      lattice += dx * dx * (-2.0 * block.kernel.derivative(r) / r) * (i * dx) * (i * dx);
    }
  }
  CHECK(lattice / 2.0 == Approx(0.9908).epsilon(1e-3));
  CHECK(xx - xx0 == Approx(diffusivity * lattice * duration).epsilon(1e-3));
  CHECK(xx - xx0 == Approx(yy - yy0).epsilon(1e-9));  // the lattice is square
  CHECK(mass == Approx(mass0).epsilon(1e-9));
}

TEST_CASE("seepage: closed boundaries keep the water of a van Genuchten soil", "[sph][seepage]") {
  const double dx = 0.05;
  Block block = walled_block(12, dx);
  const std::size_t soil = block.particles.soil_count;
  HydraulicMaterial material;
  material.retention.law = RetentionCurve::Law::van_genuchten;
  material.retention.van_genuchten = VanGenuchten{1e-4, 1.6, 0.05, 0.95};
  material.permeability.law = Permeability::Law::van_genuchten;
  material.permeability.liquid = 1e-5;
  material.permeability.liquid_exponent = 0.5;
  material.porosity = 0.38;
  std::vector<double> initial(soil);
  const Eigen::Vector2d centre(0.2, 0.4);
  for (std::size_t i = 0; i < soil; ++i) {
    const double r2 = (block.particles.position[i] - centre).squaredNorm();
    initial[i] = -200e3 + 180e3 * std::exp(-r2 / 0.02);  // suction 20 to 200 kPa
  }
  // Gravity on: the elevation head drives water down onto the impermeable floor as well.
  std::vector<terms::WallHydraulics> conditions(block.walls.size());
  Seepage<2> seepage(material, parameters(true), initial, conditions);
  seepage.setup(block.particles, block.walls, block.search, block.kernel);
  const double water = seepage.water_volume();
  const double dt = seepage.stable_time_step();
  for (int step = 0; step < 400; ++step) seepage.advance(dt);
  double moved = 0.0;
  for (std::size_t i = 0; i < soil; ++i) {
    moved = std::max(moved, std::abs(seepage.pressure()[i] - initial[i]));
  }
  CHECK(moved > 10e3);  // the water did move
  CHECK(std::abs(seepage.water_volume() - water) / water < 1e-6);
  CHECK(std::abs(seepage.water_volume() - water) / water < 1e-12);  // in fact to round-off
  CHECK(seepage.boundary_inflow() == 0.0);
}

TEST_CASE("seepage: a held pressure on a wall drains the column at the balance of its inflow",
          "[sph][seepage]") {
  // The walled block with its top wall permeable (p_w = 0): water comes in through it only,
  // and the water gained equals the inflow counted at the wall.
  const double dx = 0.05;
  scenes::SoilDomain domain;
  const double side = 10 * dx;
  domain.regions.push_back(geometry::Polygon{{{0, 0}, {side, 0}, {side, side}, {0, side}}, 0});
  domain.initial_stress = scenes::InitialStress::none;
  geometry::WallPolyline box, top;
  box.points = {{0, side}, {0, 0}, {side, 0}, {side, side}};
  top.points = {{side, side}, {0, side}};
  domain.walls = {box, top};
  scenes::DomainParticles built = scenes::build_domain(domain, dx, 1.2 * dx, 2000.0, 9.81, false);
  std::vector<terms::WallHydraulics> conditions(built.walls.size());
  for (std::size_t e = 0; e < built.walls.size(); ++e) {
    if (built.wall_polyline[e] == 1) conditions[e] = {terms::HydraulicWall::prescribed, 0.0};
  }
  Block block;
  block.particles = std::move(built.particles);
  block.walls = std::move(built.walls);
  finish(block, dx);
  const std::size_t soil = block.particles.soil_count;
  Seepage<2> seepage(linear_medium(80e6), parameters(false), std::vector<double>(soil, -400e3),
                     conditions);
  seepage.setup(block.particles, block.walls, block.search, block.kernel);
  const double water = seepage.water_volume();
  const double dt = seepage.stable_time_step();
  for (int step = 0; step < 300; ++step) seepage.advance(dt);
  CHECK(seepage.boundary_inflow() > 0.0);
  CHECK(seepage.water_volume() - water == Approx(seepage.boundary_inflow()).epsilon(1e-10));
  // Wetting from above: suction falls, most near the top, and stays within [0, 400 kPa].
  for (std::size_t i = 0; i < soil; ++i) {
    CHECK(seepage.suction(i) >= -1e-6);
    CHECK(seepage.suction(i) <= 400e3 + 1e-6);
  }
}

TEST_CASE("seepage: compressing the skeleton raises the liquid pressure (coupling signs)",
          "[sph][seepage]") {
  Block block = lattice_block(6, 0.05);
  const std::size_t soil = block.particles.soil_count;
  const double volume = 0.05 * 0.05, n = 0.3;
  SECTION("unsaturated, linear curve: S_r' = n S_r / (n + dV/V) at fixed liquid volume") {
    Seepage<2> seepage(linear_medium(), parameters(false), std::vector<double>(soil, -300e3), {});
    seepage.setup(block.particles, block.walls, block.search, block.kernel);
    const double strain = -0.01;  // volumetric, tension positive: compression
    seepage.change_volume(7, volume * (1.0 + strain));
    const double saturation = n * 0.7 / (n + strain);
    CHECK(seepage.saturation()[7] == Approx(saturation).epsilon(1e-12));
    CHECK(seepage.suction(7) == Approx((1.0 - saturation) / 1e-6).epsilon(1e-10));
    CHECK(seepage.suction(7) < 300e3);  // wetter, so less suction
    // Eq 6.29 integrated: the grains keep their volume.
    CHECK(seepage.porosity()[7] == Approx(1.0 - (1.0 - n) / (1.0 + strain)).epsilon(1e-14));
    CHECK(seepage.suction(8) == Approx(300e3).epsilon(1e-14));  // others untouched
  }
  SECTION("saturated: p_l rises by K_l ln(n / (n + dV/V)), about K_l / n per unit compression") {
    const double bulk = 2.15e9;
    Seepage<2> seepage(linear_medium(bulk), parameters(false), std::vector<double>(soil, 10e3), {});
    seepage.setup(block.particles, block.walls, block.search, block.kernel);
    const double strain = -1e-5;
    seepage.change_volume(7, volume * (1.0 + strain));
    const double rise = bulk * std::log(n / (n + strain));
    CHECK(seepage.pressure()[7] - 10e3 == Approx(rise).epsilon(1e-8));
    CHECK(rise == Approx(-bulk * strain / n).epsilon(1e-4));
    CHECK(seepage.pressure()[7] > 10e3);
  }
}

TEST_CASE("seepage: the skeleton's pore volume handed over replaces the storage's estimate",
          "[sph][seepage]") {
  // A saturated particle (p_l = 10 kPa, S_r = 1 on the linear curve) with the fixed-stress
  // storage 1/K_dr: the stage follows its skeleton from here, so its pores are V n at 10 kPa.
  Block block = lattice_block(6, 0.05);
  const std::size_t soil = block.particles.soil_count;
  const double volume = 0.05 * 0.05, n = 0.3, bulk = 2.15e9, compressibility = 1.0 / 8.0e6;
  const double p0 = 10e3;
  HydraulicMaterial material = linear_medium(bulk);
  material.skeleton_compressibility = compressibility;
  Seepage<2> seepage(material, parameters(false), std::vector<double>(soil, p0), {});
  seepage.setup(block.particles, block.walls, block.search, block.kernel);
  seepage.follow_skeleton();
  CHECK(seepage.content()[7] == Approx(volume * n * std::exp(p0 / bulk)).epsilon(1e-14));
  CHECK(seepage.pore_volume(7) == Approx(volume * n).epsilon(1e-14));
  // The skeleton closes its pores by 1e-5 of them at constant water: the content's closed form
  // Theta = P' exp(p / K_l) exp((p - p0) / (n K_dr)) at Theta = V n exp(p0 / K_l) gives
  // p - p0 = -ln(1 - 1e-5) / (1 / K_l + 1 / (n K_dr)).
  const double closed = volume * n * (1.0 - 1e-5);
  seepage.set_pore_volume(7, closed);
  const double rise = -std::log(1.0 - 1e-5) / (1.0 / bulk + compressibility / n);
  CHECK(seepage.pressure()[7] - p0 == Approx(rise).epsilon(1e-8));
  CHECK(seepage.content()[7] == Approx(volume * n * std::exp(p0 / bulk)).epsilon(1e-14));
  // Eq 6.29: the grains keep their volume V (1 - n).
  CHECK(seepage.porosity()[7] == Approx(closed / (volume * (1.0 - n) + closed)).epsilon(1e-14));
  // The stage now counts the skeleton's response to that rise (its storage's estimate) ...
  const double estimate = closed * std::exp(rise * compressibility / n);
  CHECK(seepage.pore_volume(7) == Approx(estimate).epsilon(1e-8));
  // ... and a skeleton that did just that leaves the pressure where it is.
  const double pressure = seepage.pressure()[7];
  seepage.set_pore_volume(7, seepage.pore_volume(7));
  CHECK(seepage.pressure()[7] == Approx(pressure).epsilon(1e-12));
  CHECK(seepage.suction(8) == Approx(-p0).epsilon(1e-14));  // the others untouched
  // Pores that close are refused, naming the particle.
  CHECK_THROWS_WITH(seepage.set_pore_volume(9, -1e-6), Catch::Contains("soil particle 9"));
}

TEST_CASE("seepage: the pressure of a content inverts the retention curve", "[sph][seepage]") {
  HydraulicMaterial material;
  material.retention.law = RetentionCurve::Law::van_genuchten;
  material.retention.van_genuchten = VanGenuchten{1.5e-3, 1.6, 0.0, 0.9};  // Table 6.4
  material.liquid_bulk_modulus = 2.15e9;
  for (const double pressure : {-2.5e3, -750.0, -1.0, 0.0, 5e3, -800e3}) {
    const double content = material.pore_content(pressure, 0.0);
    CHECK(material.pressure_of(content, 0.0, -100.0) ==
          Approx(pressure).margin(1e-9 * std::max(1.0, std::abs(pressure))));
  }
  // The slope is the derivative of the content (central difference).
  const double p = -2.5e3, h = 1e-2;
  const double difference =
      (material.pore_content(p + h, 0.0) - material.pore_content(p - h, 0.0)) / (2.0 * h);
  CHECK(material.pore_content_slope(p, 0.0) == Approx(difference).epsilon(1e-6));
}

namespace {
// The walled block of side `count` dx with its floor a polyline of its own, of `floor`'s
// condition; sides impermeable, the top open.
Block block_on_floor(int count, double dx, std::vector<terms::WallHydraulics>& conditions,
                     terms::WallHydraulics floor) {
  scenes::SoilDomain domain;
  const double side = count * dx;
  domain.regions.push_back(geometry::Polygon{{{0, 0}, {side, 0}, {side, side}, {0, side}}, 0});
  domain.initial_stress = scenes::InitialStress::none;
  geometry::WallPolyline left, bottom, right;
  left.points = {{0, side}, {0, 0}};
  bottom.points = {{0, 0}, {side, 0}};
  right.points = {{side, 0}, {side, side}};
  domain.walls = {left, bottom, right};
  scenes::DomainParticles built = scenes::build_domain(domain, dx, 1.2 * dx, 2000.0, 9.81, false);
  conditions.assign(built.walls.size(), terms::WallHydraulics{});
  for (std::size_t e = 0; e < built.walls.size(); ++e) {
    if (built.wall_polyline[e] == 1) conditions[e] = floor;
  }
  Block block;
  block.particles = std::move(built.particles);
  block.walls = std::move(built.walls);
  finish(block, dx);
  return block;
}
}  // namespace

TEST_CASE("seepage: a drained floor lets water out of a saturated soil and never in",
          "[sph][seepage]") {
  // The drainage layer of thesis §6.4.4 (the Masa-sand slope's toe): a seepage face. Under
  // gravity, an unsaturated column above it keeps its water (a held p_w = 0 instead feeds it:
  // the wrong condition for a drain); a saturated one drains through it, the water lost equal
  // to the outflow counted at the floor, and the outflow never reverses.
  const double dx = 0.05;
  const terms::WallHydraulics drain{terms::HydraulicWall::drained, 0.0};
  const terms::WallHydraulics held{terms::HydraulicWall::prescribed, 0.0};
  auto run = [&](terms::WallHydraulics floor, double pressure, int steps,
                 std::vector<double>* inflows) {
    std::vector<terms::WallHydraulics> conditions;
    Block block = block_on_floor(8, dx, conditions, floor);
    const std::size_t soil = block.particles.soil_count;
    Seepage<2> seepage(linear_medium(80e6), parameters(true), std::vector<double>(soil, pressure),
                       conditions);
    seepage.setup(block.particles, block.walls, block.search, block.kernel);
    const double water = seepage.water_volume();
    const double dt = seepage.stable_time_step();
    for (int step = 0; step < steps; ++step) {
      seepage.advance(dt);
      if (inflows) inflows->push_back(seepage.boundary_inflow());
    }
    return std::make_pair(seepage.water_volume() - water, seepage.boundary_inflow());
  };
  SECTION("unsaturated (50 kPa of suction): the drain takes nothing, a held p_w feeds it") {
    const auto [drained_gain, drained_inflow] = run(drain, -50e3, 200, nullptr);
    CHECK(drained_inflow == 0.0);
    CHECK(std::abs(drained_gain) < 1e-14);
    const auto [held_gain, held_inflow] = run(held, -50e3, 200, nullptr);
    CHECK(held_inflow > 0.0);
    CHECK(held_gain == Approx(held_inflow).epsilon(1e-10));
  }
  SECTION("saturated (5 kPa above the air): water leaves through the drain only") {
    std::vector<double> inflows;
    const auto [gain, inflow] = run(drain, 5e3, 300, &inflows);
    CHECK(inflow < 0.0);
    CHECK(gain == Approx(inflow).epsilon(1e-10));
    for (std::size_t k = 1; k < inflows.size(); ++k) CHECK(inflows[k] <= inflows[k - 1]);
  }
}
