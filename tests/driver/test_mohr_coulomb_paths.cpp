// The driver with the library's Mohr-Coulomb models (models/mohr_coulomb.hpp): drained triaxial
// and plane-strain peaks against the closed-form strengths, the reference against the schemes,
// and the convergence of the thesis explicit scheme towards the reference.
//
// Closed forms (Mohr-Coulomb in principal stresses, compression positive, sigma_1' >= sigma_3'):
//   sigma_1' - sigma_3' = (sigma_1' + sigma_3') sin(phi) + 2 c cos(phi)   (thesis Eq 3.54's plane)
// Triaxial compression, sigma_3' = confinement: q = (2 s3 sin(phi) + 2 c cos(phi)) / (1 -
// sin(phi)). Triaxial extension, sigma_1' = confinement:   q = (2 s1 sin(phi) + 2 c cos(phi)) / (1
// + sin(phi)). Plane-strain biaxial with psi = 0: sigma_zz stays intermediate and the in-plane pair
// obeys the compression relation, sigma_yy' - sigma_xx' = (2 s3 sin(phi) + 2 c cos(phi)) / (1 -
// sin(phi)).
#include <catch2/catch.hpp>
#include <cmath>

#include "driver/reference.hpp"
#include "driver_test_support.hpp"
#include "models/model_factory.hpp"

using namespace shearband;
using namespace shearband::testing;

namespace {
const double kConfining = 100.0e3, kCohesion = 10.0e3, kFriction = 30.0 * M_PI / 180.0;

std::string material(const std::string& scheme, double dilation = 0.0,
                     const std::string& softening = "") {
  return "[material]\nmodel = \"" +
         std::string(softening.empty() ? "mohr-coulomb" : "mohr-coulomb-softening") +
         "\"\nE = 20.0e6\nnu = 0.3\ncohesion = 10.0e3\nfriction_angle = 30.0\n"
         "dilation_angle = " +
         std::to_string(dilation) + "\n" + softening + "[integration]\nscheme = \"" + scheme +
         "\"\n";
}

struct Case {
  std::unique_ptr<Model> model;
  TestProgram program;
};

Case make_case(const std::string& material_text, const std::string& type, int steps,
               double axial_strain = 0.02) {
  Config config = Config::from_string(
      material_text + "[test]\ntype = \"" + type +
          "\"\nconfining_stress = 100.0e3\naxial_strain = " + std::to_string(axial_strain) +
          "\nsteps = " + std::to_string(steps) + "\n",
      "mc.toml");
  ConfigSection section = config.section("material");
  ConfigSection integration = config.section_or_empty("integration");
  Case result{make_model(section, integration), read_test_program(config)};
  config.reject_unknown();
  return result;
}

double peak_q(const DriveRun& run) {
  return summarise(run).peak_q;
}

double max_error(const DriveRun& run, const ReferenceRun& reference, double scale) {
  double worst = 0.0;
  for (std::size_t r = 0; r < run.rows.size(); ++r) {
    worst = std::max(
        worst, relative_stress_error(run.rows[r].state.stress, reference.states[r].stress, scale));
  }
  return worst;
}
}  // namespace

TEST_CASE("Mohr-Coulomb drained triaxial peaks equal the closed-form strengths",
          "[driver][mohr-coulomb]") {
  const double s = std::sin(kFriction), c = std::cos(kFriction);
  const double compression = (2.0 * kConfining * s + 2.0 * kCohesion * c) / (1.0 - s);
  const double extension = (2.0 * kConfining * s + 2.0 * kCohesion * c) / (1.0 + s);
  for (const char* scheme : {"return-mapping", "thesis-explicit", "substepping"}) {
    INFO(scheme);
    Case tc = make_case(material(scheme), "triaxial-compression", 40);
    const DriveRun a = run_scheme(*tc.model, tc.program);
    REQUIRE_FALSE(a.failed);
    CHECK(peak_q(a) == Approx(compression).epsilon(1e-8));
    Case te = make_case(material(scheme), "triaxial-extension", 40);
    const DriveRun b = run_scheme(*te.model, te.program);
    REQUIRE_FALSE(b.failed);
    CHECK(peak_q(b) == Approx(extension).epsilon(1e-8));
    // The lateral stress is held through the plastic steps.
    for (const DriveRow& row : a.rows) {
      CHECK(std::abs(components_from_mandel(row.state.stress)(0) + kConfining) <=
            1e-10 * kConfining);
    }
  }
}

// A softening peak reached from the elastic side: the residual of the held lateral stress has a
// kink there (elastic slope before, softening after) on which Newton alone cycles; the stepper's
// bracketed search must find the root. The material is the start point of the calibration test
// (tests/driver/test_calibration_model.cpp), where Newton alone failed at step 295 of 400 at
// 200 kPa. By the snap-back condition of tests/driver/test_snap_back.cpp this material snaps
// back at its peak for eta above 79.4 (50 kPa), 45.9 (100 kPa) and 24.9 (200 kPa); eta = 25, so
// at 200 kPa the driver stops with the snap-back message unless snap_through is set, and then
// the curve drops at the peak. The peak is the closed-form compression strength with the peak c
// and phi, met within one strain step's share of the elastic slope.
TEST_CASE("softening triaxial compression passes the peak with the lateral stress held",
          "[driver][mohr-coulomb][mixed]") {
  const double friction = 33.0 * M_PI / 180.0;
  const std::string text =
      "[material]\nmodel = \"mohr-coulomb-softening\"\nE = 14.0e6\nnu = 0.3\n"
      "cohesion = 10.0e3\nfriction_angle = 33.0\ndilation_angle = 10.0\n"
      "cohesion_residual = 2.0e3\nfriction_angle_residual = 17.0\n"
      "dilation_angle_residual = 5.0\nsoftening_rate = 25.0\n";
  for (double confining : {50.0e3, 100.0e3, 200.0e3}) {
    for (bool snap_through : {false, true}) {
      INFO(confining << (snap_through ? " with snap-through" : ""));
      const DriveCase softening =
          drive_case(text + "[test]\ntype = \"triaxial-compression\"\nconfining_stress = " +
                         std::to_string(confining) + "\naxial_strain = 0.05\nsteps = 400\n",
                     "softening.toml");
      const auto& model = softening.model;
      const TestProgram& program = softening.program;
      DriveSettings settings;
      settings.localisation = false;
      settings.stepper.snap_through = snap_through;
      const DriveRun run = run_scheme(*model, program, settings);
      const double s = std::sin(friction), c = std::cos(friction);
      const double strength = (2.0 * confining * s + 2.0 * kCohesion * c) / (1.0 - s);
      if (confining == 200.0e3 && !snap_through) {
        REQUIRE(run.failed);
        CHECK_THAT(run.failure, Catch::Matchers::Contains("snap-back"));
        CHECK(invariants(run.rows.back().state.stress).q == Approx(strength).epsilon(5e-3));
        continue;
      }
      REQUIRE_FALSE(run.failed);
      const DriveSummary summary = summarise(run);
      CHECK(summary.peak_q == Approx(strength).epsilon(5e-3));
      CHECK(summary.peak_q <= strength * (1.0 + 1e-9));
      CHECK(summary.residual_q < 0.9 * summary.peak_q);
      for (const DriveRow& row : run.rows) {
        const Vector6 stress = components_from_mandel(row.state.stress);
        CHECK(std::abs(0.5 * (stress(0) + stress(2)) + confining) <= 1e-10 * confining);
      }
    }
  }
}

TEST_CASE("Mohr-Coulomb plane-strain biaxial with psi = 0: sigma_zz intermediate, closed-form peak",
          "[driver][mohr-coulomb]") {
  const double s = std::sin(kFriction), c = std::cos(kFriction);
  const double difference = (2.0 * kConfining * s + 2.0 * kCohesion * c) / (1.0 - s);
  Case bc = make_case(material("return-mapping"), "biaxial", 40);
  const DriveRun run = run_scheme(*bc.model, bc.program);
  REQUIRE_FALSE(run.failed);
  double peak = 0.0;
  for (const DriveRow& row : run.rows) {
    const Vector6 stress = components_from_mandel(row.state.stress);
    peak = std::max(peak, stress(0) - stress(1));
    CHECK(stress(2) <= stress(0) + 1e-9 * kConfining);  // sigma_zz between sigma_yy and sigma_xx
    CHECK(stress(2) >= stress(1) - 1e-9 * kConfining);
  }
  CHECK(peak == Approx(difference).epsilon(1e-8));
  CHECK(run.rows.back().region == Region::plane);
}

TEST_CASE("Mohr-Coulomb reference: matches return mapping and is self-consistent",
          "[driver][mohr-coulomb][reference]") {
  const char* types[] = {"triaxial-compression", "triaxial-extension", "biaxial",  "simple-shear",
                         "undrained-triaxial",   "oedometer",          "isotropic"};
  for (const char* type : types) {
    INFO(type);
    Case mc = make_case(material("return-mapping"), type, 8);
    const MaterialState initial = initial_state(*mc.model, mc.program);
    const ReferenceRun reference = run_reference(*mc.model, mc.program, initial, 1e-10);
    const ReferenceRun tight = run_reference(*mc.model, mc.program, initial, 1e-12);
    REQUIRE(reference.ok);
    REQUIRE(tight.ok);
    double self = 0.0;
    for (std::size_t r = 0; r < reference.states.size(); ++r) {
      self = std::max(self, relative_stress_error(reference.states[r].stress,
                                                  tight.states[r].stress, kConfining));
    }
    CHECK(self < 1e-8);
    const DriveRun run = run_scheme(*mc.model, mc.program);
    // Proportional paths in principal space: the return mapping is exact, so the difference
    // is the reference's own error.
    CHECK(max_error(run, tight, kConfining) < 1e-8);
  }
}

TEST_CASE("thesis explicit scheme converges to the reference at second order (softening biaxial)",
          "[driver][mohr-coulomb][convergence]") {
  // Measured on this path: 3.26e-5, 8.24e-6, 2.06e-6 for 25, 50, 100 steps (order 1.99).
  const std::string softening =
      "friction_angle_residual = 20.0\ncohesion_residual = 2.0e3\nsoftening_rate = 10.0\n";
  std::vector<double> errors;
  for (int steps : {25, 50, 100}) {
    Case mc = make_case(material("thesis-explicit", 0.0, softening), "biaxial", steps, 0.05);
    const DriveRun run = run_scheme(*mc.model, mc.program);
    REQUIRE_FALSE(run.failed);
    const ReferenceRun reference =
        run_reference(*mc.model, mc.program, initial_state(*mc.model, mc.program), 1e-11);
    REQUIRE(reference.ok);
    errors.push_back(max_error(run, reference, kConfining));
  }
  const double order = std::log(errors[0] / errors[2]) / std::log(4.0);
  INFO("errors " << errors[0] << " " << errors[1] << " " << errors[2] << " order " << order);
  CHECK(order > 1.7);
  CHECK(order < 2.3);
}
