// The staggered scheme's volume handover (Engine::hand_volumes_to_stage, CouplingParameters::
// porosity_update; docs/sph.md "The staggered scheme") against Terzaghi's one-dimensional
// consolidation, the closed form of an elastic column whose pore pressure equalises through its
// top:
//   p(z, t) = p_0 sum_m (2 / M_m) sin(M_m z / L) exp(-M_m^2 T_v),  M_m = (2m + 1) pi / 2,
//   T_v = c_v t / L^2,  c_v = (k / gamma_w) / (S_r / M + n S_r / K_l + n a_s),
// z the depth below the drained plane, L the drainage length, M = E (1 - nu) / ((1 + nu)(1 - 2 nu))
// the constrained modulus, the denominator the storage (Terzaghi 1943; Verruijt, Soil Mechanics,
// ch. 15), with the skeleton's 1/M, the water's n/K_l and the retention curve's n a_s.
//
// The column is laterally confined (free-slip sides, no-slip base, impermeable walls), without
// gravity, at p_0 = -20 kPa of liquid pressure (a suction, on a retention curve so flat that
// S_r = 1 - 2e-6: saturated in all but name), its skeleton at sigma' = p_0 in the plane (tension
// positive: compressed), so its total stress is zero and it is at rest; at t = 0 its top row is
// held at p_l = 0. The suction goes, the skeleton swells: Terzaghi's problem with the signs
// reversed, which keeps the soil pressed against its walls (a column that shrinks would leave
// them, and be no oedometer). The flow's storage carries the fixed-stress term 1/K (K the bulk
// modulus), so between relaxations the flow sees a skeleton that deforms with its pressure at
// constant mean total stress, not the oedometric one. With the handover the relaxed skeleton's
// volume replaces that estimate and the column follows c_v with M; without it the flow keeps the
// estimate and follows c_v with K in place of M (0.62 of it at nu = 0.3): the test asserts both,
// each against its own closed form, and that each misses the other's.
#include <catch2/catch.hpp>
#include <cmath>
#include <map>

#include "config/config.hpp"
#include "core/tensor.hpp"
#include "models/model_factory.hpp"
#include "scene_test_support.hpp"
#include "sph/scenes/gravity_scene_support.hpp"
#include "sph/terms/seepage.hpp"

using namespace shearband;
using namespace shearband::sph;
using geometry::Point;

namespace {

constexpr double kDensity = 2000.0, kSpacing = 0.05, kWidth = 0.25, kHeight = 1.0;
constexpr double kYoung = 10.0e6, kPoisson = 0.3, kPorosity = 0.3, kLiquidBulk = 2.15e9;
constexpr double kConductivity = 1.0e-6;  // k (m/s)
constexpr double kUnitWeight = 1000.0 * 9.81;
constexpr double kSuction = 20.0e3;  // -p_0 (Pa)
constexpr double kSlope = 1.0e-10;   // a_s of the linear curve S_r = 1 - a_s s (1/Pa)

double terzaghi(double depth_ratio, double time_factor) {
  double sum = 0.0;
  for (int m = 0; m < 200; ++m) {
    const double root = (2 * m + 1) * M_PI / 2.0;
    sum += 2.0 / root * std::sin(root * depth_ratio) * std::exp(-root * root * time_factor);
  }
  return sum;
}

std::unique_ptr<Engine<2>> saturated_column() {
  Config config = Config::from_string(
      "[material]\nmodel = \"linear-elastic\"\nE = 10.0e6\nnu = 0.3\n", "material.toml");
  ConfigSection material = config.section("material");
  ConfigSection integration = config.section_or_empty("integration");
  MaterialTable table;
  table.add(make_model(material, integration), kDensity);
  scenes::SoilDomain domain = testing::confined_column(kWidth, kHeight);
  domain.initial_stress = scenes::InitialStress::none;
  PhysicsSettings physics;
  physics.spacing = kSpacing;
  physics.density = kDensity;
  physics.courant = 0.2;
  physics.gravity.enabled = false;
  physics.damping.enabled = true;
  scenes::DomainParticles built =
      scenes::build_domain(domain, kSpacing, 1.2 * kSpacing, kDensity, 9.81, false);
  // sigma' = p_0 in the plane, 2 nu p_0 out of it (plane strain): zero total stress.
  Vector6 stress = Vector6::Zero();
  stress << -kSuction, -kSuction, -2.0 * kPoisson * kSuction, 0.0, 0.0, 0.0;
  for (std::size_t i = 0; i < built.particles.soil_count; ++i) {
    built.particles.state[i].stress = mandel_from_components(stress);
  }
  return scenes::make_unsaturated_engine(physics, std::move(table), std::move(built));
}

// The column's errors against the closed form with consolidation coefficient c_v, of |p_0| (the
// rows' mean pressures) and of their final heave.
struct Errors {
  double pressure = 0.0, heave = 0.0;
  void take(const Engine<2>& engine, const std::vector<Point>& start, double drainage, double cv);
};

double constrained_modulus() {
  return kYoung * (1.0 - kPoisson) / ((1.0 + kPoisson) * (1.0 - 2.0 * kPoisson));
}
double bulk_modulus() {
  return kYoung / (3.0 * (1.0 - 2.0 * kPoisson));
}
double consolidation_coefficient(double modulus) {
  const double saturation = 1.0 - kSlope * kSuction;  // within 2e-6 through the run
  return kConductivity / kUnitWeight /
         (saturation / modulus + kPorosity * saturation / kLiquidBulk + kPorosity * kSlope);
}

void Errors::take(const Engine<2>& engine, const std::vector<Point>& start, double drainage,
                  double cv) {
  const double time_factor = cv * engine.time() / (drainage * drainage);
  std::map<long, double> sums;
  std::map<long, int> counts;
  for (std::size_t i = 0; i < start.size(); ++i) {
    const long row = std::lround(start[i].y() / kSpacing - 0.5);
    sums[row] += engine.seepage()->pressure()[i];
    ++counts[row];
  }
  for (const auto& [row, sum] : sums) {
    const double depth = drainage - (row + 0.5) * kSpacing;
    const double expected = -kSuction * terzaghi(depth / drainage, time_factor);
    pressure = std::max(pressure, std::abs(sum / counts[row] - expected) / kSuction);
  }
  // The heave at the centres y0 of rows 5, 10 and 15 (the last four rows, 1.7 kernel supports,
  // below the top): the rows' volume changes below y0 (half of its own row's), against the
  // oedometric strain (p - p_0) / M summed over the column below y0, from the series integrated,
  // (|p_0| / M) [y0 - sum_m (2 L / M_m^2) exp(-M_m^2 T_v) cos(M_m (1 - y0 / L))]. The volumes,
  // not the displacements: the rows' displacements carry a zigzag from row to row (strains of
  // 1.25e-3 and 1.77e-3 in turn where the volumes and the stresses have 1.37e-3), a mode the
  // corrected velocity gradient does not see, that puts the rows 8-11 % above the closed form in
  // both runs (docs/sph.md).
  std::map<long, double> strain;
  for (std::size_t i = 0; i < start.size(); ++i) {
    const long row = std::lround(start[i].y() / kSpacing - 0.5);
    const auto& particles = engine.particles();
    strain[row] += (particles.mass[i] / particles.density[i] / (kSpacing * kSpacing) - 1.0) /
                   double(counts[row]);
  }
  for (const long row : {5L, 10L, 15L}) {
    const double y0 = (row + 0.5) * kSpacing;
    double integral = y0;
    for (int m = 0; m < 200; ++m) {
      const double root = (2 * m + 1) * M_PI / 2.0;
      integral -= 2.0 * drainage / (root * root) * std::exp(-root * root * time_factor) *
                  std::cos(root * (1.0 - y0 / drainage));
    }
    double rise = 0.5 * strain[row] * kSpacing;
    for (long below = 0; below < row; ++below) rise += strain[below] * kSpacing;
    const double final_rise = kSuction * y0 / constrained_modulus();
    heave =
        std::max(heave, std::abs(rise - kSuction * integral / constrained_modulus()) / final_rise);
  }
}

struct Consolidation {
  Errors oedometric, bulk;  // against c_v with M, and with K in its place
  long relaxations = 0;
  double porosity_change = 0.0;  // largest |n - n0| at the end
  // Largest |n - (1 - (1 - n0) V0 / V)| at the end, V the particle's volume m / rho (Eq 6.29
  // with the grains' volume kept), V0 = dx^2 its volume at the start.
  double porosity_error = 0.0;
};

Consolidation consolidate(bool porosity_update) {
  auto engine = saturated_column();
  auto& particles = engine->particles();
  const std::size_t soil = particles.soil_count;
  std::vector<Point> start(particles.position.begin(), particles.position.begin() + soil);

  terms::HydraulicMaterial water;
  water.retention.law = RetentionCurve::Law::linear;
  water.retention.linear.slope = kSlope;
  water.permeability.liquid = kConductivity;
  water.porosity = kPorosity;
  water.liquid_bulk_modulus = kLiquidBulk;
  water.skeleton_compressibility = 1.0 / bulk_modulus();
  terms::SeepageParameters hydraulics;
  terms::CouplingParameters coupling;
  coupling.suction_change = 250.0;
  coupling.minimum_steps = 200;
  coupling.maximum_steps = 40000;
  coupling.kinetic_energy_ratio = 1e-4;
  coupling.porosity_update = porosity_update;
  engine->couple_seepage(
      std::make_unique<terms::Seepage<2>>(water, hydraulics, std::vector<double>(soil, -kSuction),
                                          std::vector<terms::WallHydraulics>(3)),
      coupling);
  // The drained plane is the held top row's centre: L = H - dx / 2 above the impermeable base.
  const double drainage = kHeight - 0.5 * kSpacing;
  std::vector<std::size_t> top_row;
  for (std::size_t i = 0; i < soil; ++i) {
    if (start[i].y() > drainage - 0.25 * kSpacing) top_row.push_back(i);
  }
  engine->coupled_seepage()->hold_only(top_row, 0.0);

  Consolidation result;
  const double cv = consolidation_coefficient(constrained_modulus());
  for (const double time_factor : {0.05, 0.1, 0.2, 0.5, 1.0}) {
    while (cv * engine->time() / (drainage * drainage) < time_factor) engine->step();
    result.oedometric.take(*engine, start, drainage, cv);
    result.bulk.take(*engine, start, drainage, consolidation_coefficient(bulk_modulus()));
  }
  result.relaxations = engine->relaxation().relaxations;
  for (std::size_t i = 0; i < soil; ++i) {
    const double n = engine->seepage()->porosity()[i];
    const double volume = particles.mass[i] / particles.density[i];
    result.porosity_change = std::max(result.porosity_change, std::abs(n - kPorosity));
    result.porosity_error =
        std::max(result.porosity_error,
                 std::abs(n - (1.0 - (1.0 - kPorosity) * kSpacing * kSpacing / volume)));
  }
  return result;
}

}  // namespace

TEST_CASE("consolidation: the relaxed skeleton's volume handed to the flow gives Terzaghi's c_v",
          "[sph][unsaturated]") {
  const Consolidation handed = consolidate(true);
  INFO("with the handover, against c_v with M: pressure error "
       << handed.oedometric.pressure << " of |p_0|, heave error " << handed.oedometric.heave
       << "; against c_v with K: " << handed.bulk.pressure << "; " << handed.relaxations
       << " relaxations, porosity moved " << handed.porosity_change);
  CHECK(handed.oedometric.pressure < 0.03);
  CHECK(handed.oedometric.heave < 0.05);
  CHECK(handed.bulk.pressure > 0.08);
  // The grains keep their volume: n changes by (1 - n) times the volumetric strain, about
  // (1 - n) |p_0| / M = 1.0e-3 in the drained top. The skeleton moves only in the relaxations,
  // each followed by its handover, so the particles' volumes now are the ones handed over.
  CHECK(handed.porosity_change > 0.8 * (1.0 - kPorosity) * kSuction / constrained_modulus());
  CHECK(handed.porosity_error < 1e-6 * handed.porosity_change);

  const Consolidation kept = consolidate(false);
  INFO("without it, against c_v with K: pressure error "
       << kept.bulk.pressure << ", heave error " << kept.bulk.heave
       << " of |p_0|; against c_v with M: " << kept.oedometric.pressure);
  CHECK(kept.bulk.pressure < 0.03);
  CHECK(kept.bulk.heave < 0.05);
  CHECK(kept.oedometric.pressure > 0.08);
  CHECK(kept.porosity_change == 0.0);
}
