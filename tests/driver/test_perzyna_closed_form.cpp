// Perzyna von Mises (models/von_mises_perzyna.hpp, thesis Eqs 3.49-3.53) in the driver against
// the closed form of a uniaxial-stress and a drained triaxial path with N = 1 and linear
// hardening: backward-Euler return mapping (many steps) and the CVODE reference both match it.
//
// Closed form (derived here). With the lateral stress held and the axial strain rate e' (its
// magnitude) constant, the deviator keeps its direction and von Mises is pressure-independent, so
// both paths give the same q = |sigma_a - sigma_lateral|. The viscoplastic flow
// eps_vp' = lambda' df/dsigma, df/dsigma = s / (2 sqrt J2), has the axial part lambda'/sqrt3, so
// q' = E (e' - lambda'/sqrt3). With r = sqrt(J2) = q/sqrt3, f = r - (sigma_0/sqrt3 + H lambda)
// (Eq 3.53) and lambda' = f / (sigma_0 eta) (Eqs 3.49-3.51, N = 1), the overstress obeys the
// linear ODE
//   f' = a - f / tau,   a = E e' / sqrt3,   tau = sigma_0 eta / (E/3 + H),
// from f = 0 at the elastic limit t0 = sigma_0 / (E e'). With s = t - t0 > 0:
//   f = a tau (1 - exp(-s/tau)),   lambda = a tau / (sigma_0 eta) (s - tau (1 - exp(-s/tau))),
//   q = sigma_0 + sqrt3 (H lambda + f).
// Rate-independent check (eta -> 0): q' = E e' 3H / (E + 3H), the usual E_t = E H'/(E + H')
// with H' = dq/d eps_p,axial = 3H.
#include <catch2/catch.hpp>
#include <cmath>

#include "driver/reference.hpp"
#include "driver_test_support.hpp"
#include "models/model_factory.hpp"

using namespace shearband;
using namespace shearband::testing;

namespace {
constexpr double kYoung = 80.0e6, kYield = 400.0e3, kHardening = -400.0e3, kViscosity = 0.05;
constexpr double kAxialStrain = 0.02, kDuration = 0.02;

double closed_form_q(double time) {
  const double rate = kAxialStrain / kDuration;
  const double onset = kYield / (kYoung * rate);
  if (time <= onset) return kYoung * rate * time;
  const double s = time - onset;
  const double a = kYoung * rate / std::sqrt(3.0);
  const double tau = kYield * kViscosity / (kYoung / 3.0 + kHardening);
  const double decay = 1.0 - std::exp(-s / tau);
  const double overstress = a * tau * decay;
  const double multiplier = a * tau / (kYield * kViscosity) * (s - tau * decay);
  return kYield + std::sqrt(3.0) * (kHardening * multiplier + overstress);
}

struct PerzynaCase {
  std::unique_ptr<Model> model;
  TestProgram program;
};

PerzynaCase perzyna_case(double confining, int steps) {
  Config config = Config::from_string(
      "[material]\nmodel = \"von-mises-perzyna\"\nE = 80.0e6\nnu = 0.2\nyield_stress = 400.0e3\n"
      "hardening_modulus = -400.0e3\nviscosity = 0.05\nexponent = 1.0\n"
      "[test]\ntype = \"triaxial-compression\"\nconfining_stress = " +
          std::to_string(confining) +
          "\naxial_strain = 0.02\nduration = 0.02\nsteps = " + std::to_string(steps) + "\n",
      "perzyna.toml");
  ConfigSection material = config.section("material");
  ConfigSection integration = config.section_or_empty("integration");
  PerzynaCase result;
  result.model = make_model(material, integration);
  result.program = read_test_program(config);
  config.reject_unknown();
  return result;
}

// Largest |q - q_closed| / sigma_0 over the rows of a driver run.
double driver_error(double confining, int steps) {
  const PerzynaCase c = perzyna_case(confining, steps);
  const DriveRun run = run_scheme(*c.model, c.program);
  REQUIRE_FALSE(run.failed);
  double worst = 0.0;
  for (const DriveRow& row : run.rows) {
    worst = std::max(worst, std::abs(invariants(row.state.stress).q - closed_form_q(row.time)));
    // The lateral stress is held (mixed control).
    const Vector6 stress = components_from_mandel(row.state.stress);
    CHECK(std::abs(stress(0) + confining) <= 1e-10 * std::max(confining, 100.0e3));
  }
  return worst / kYield;
}
}  // namespace

TEST_CASE("Perzyna closed form: the reference matches it on uniaxial and triaxial paths",
          "[driver][perzyna][closed-form]") {
  for (double confining : {0.0, 100.0e3}) {
    const PerzynaCase c = perzyna_case(confining, 50);
    const ReferenceRun reference =
        run_reference(*c.model, c.program, initial_state(*c.model, c.program), 1e-10);
    INFO("confining " << confining << ": " << reference.failure);
    REQUIRE(reference.ok);
    double worst = 0.0;
    for (std::size_t r = 0; r < reference.states.size(); ++r) {
      const double time = kDuration * r / 50.0;
      worst =
          std::max(worst, std::abs(invariants(reference.states[r].stress).q - closed_form_q(time)));
      // The peak overstress is a tau sqrt3, about 61 kPa on q: the rate effect is visible.
    }
    INFO("worst |q - q_closed| / sigma_0 = " << worst / kYield);
    CHECK(worst / kYield < 1e-8);
    CHECK(closed_form_q(kDuration) - kYield > 0.1 * kYield);
  }
}

TEST_CASE("Perzyna closed form: backward Euler matches it at first order on both paths",
          "[driver][perzyna][closed-form][convergence]") {
  for (double confining : {0.0, 100.0e3}) {
    // dt = 1e-4 s to 2.5e-5 s against tau = 7.6e-4 s: the asymptotic range of the scheme.
    const double e200 = driver_error(confining, 200);
    const double e400 = driver_error(confining, 400);
    const double e800 = driver_error(confining, 800);
    const double order = std::log(e200 / e800) / std::log(4.0);
    INFO("confining " << confining << ": errors " << e200 << " " << e400 << " " << e800 << " order "
                      << order);
    CHECK(e800 < 2e-3);
    CHECK(e400 < e200);
    CHECK(e800 < e400);
    CHECK(order > 0.9);
    CHECK(order < 1.1);
  }
}
