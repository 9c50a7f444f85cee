// Every standard test type x every model (DESIGN.md §5): the reference's self-error (rtol against
// rtol/100), the convergence of backward-Euler return mapping towards it as the steps go
// 100 -> 200 -> 400, and the prescribed stresses of the mixed-control tests (triaxial
// compression and extension, biaxial, simple shear, true triaxial) held to 1e-10 relative at
// every step by both. Tagged [matrix] so that it can be run on its own.
//
// Expected orders. Backward Euler is first order on a plastic path where the flow direction
// turns or the rate effect matters (Simo & Hughes 1998, sec 3.3): Perzyna on every path that
// yields, Drucker-Prager on biaxial and simple shear (the deviator turns as sigma_zz or sigma_xy
// lag), Mohr-Coulomb with and without softening on simple shear (the principal axes rotate). It
// is exact (to the reference's own error) where the strain-driven return is the rate solution:
//  * elastic paths: linear-elastic, isotropic compression, and the oedometer for the
//    frictional models (none of them yields there);
//  * fixed principal axes and a fixed flow direction, where the plastic strain is the
//    multiplier times a constant flow and the end state solves F(sigma, kappa) = 0,
//    sigma = D (eps - kappa m) whatever the path (holonomic): Drucker-Prager on triaxial
//    compression, extension, undrained and true triaxial (fixed deviatoric direction, linear
//    hardening), Mohr-Coulomb perfect or softening (the dilation angle stays constant) on every
//    test but simple shear.
// Those combinations are asserted to be exact instead of asserting an order. Measured (Release,
// rtol 1e-10): self-errors <= 6e-10, fitted orders 0.90-1.00, about 2 s for the whole matrix.
#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <iostream>
#include <map>
#include <set>

#include "driver/reference.hpp"
#include "driver_test_support.hpp"
#include "models/model_factory.hpp"

using namespace shearband;
using namespace shearband::testing;

namespace {
constexpr double kScale = 100.0e3;

const char* kTests[] = {"isotropic",          "oedometer",          "triaxial-compression",
                        "triaxial-extension", "undrained-triaxial", "biaxial",
                        "simple-shear",       "true-triaxial"};

const char* kModels[] = {"linear-elastic", "drucker-prager",         "von-mises-perzyna",
                         "mohr-coulomb",   "mohr-coulomb-softening", "suction-mohr-coulomb"};

std::string material_text(const std::string& model) {
  const std::string elastic = "E = 20.0e6\nnu = 0.3\n";
  const std::string mohr_coulomb =
      "cohesion = 10.0e3\nfriction_angle = 30.0\ndilation_angle = 10.0\n";
  const std::string softening =
      "friction_angle_residual = 20.0\ncohesion_residual = 2.0e3\nsoftening_rate = 50.0\n";
  std::string text = "[material]\nmodel = \"" + model + "\"\n" + elastic;
  if (model == "drucker-prager") {
    text +=
        "friction_coefficient = 0.6\ndilatancy_coefficient = 0.2\nstrength = 20.0e3\n"
        "hardening_modulus = -2.0e5\n";
  } else if (model == "von-mises-perzyna") {
    // tau = sigma_0 eta / (G + H) ~ 1.3e-4 s against dt = 1e-4 .. 2.5e-5 s (duration 0.01 s).
    text +=
        "yield_stress = 100.0e3\nhardening_modulus = -200.0e3\nviscosity = 0.01\n"
        "exponent = 1.0\n";
  } else if (model == "mohr-coulomb") {
    text += mohr_coulomb;
  } else if (model == "mohr-coulomb-softening") {
    text += mohr_coulomb + softening;
  } else if (model == "suction-mohr-coulomb") {
    text += mohr_coulomb + softening + "A = 15.0\nB = 1.0e-5\nc_max = 20.0e3\n";
  }
  return text;
}

std::string test_text(const std::string& type, int steps) {
  const bool true_triaxial = type == "true-triaxial";
  const std::string key = true_triaxial ? "deviatoric_strain" : "axial_strain";
  // Large enough that every frictional model yields (the triaxial yield strain is about 1.2 %).
  const double target = type == "simple-shear" ? 0.02 : type == "isotropic" ? 0.01 : 0.03;
  return "[test]\ntype = \"" + type + "\"\nconfining_stress = 100.0e3\n" + key + " = " +
         std::to_string(target) + "\nsteps = " + std::to_string(steps) + "\nduration = 0.01\n" +
         (true_triaxial ? "lode_angle = 20.0\n" : "");
}

struct Setup {
  std::unique_ptr<Model> model;
  TestProgram program;
};

Setup setup(const std::string& model, const std::string& type, int steps) {
  Config config = Config::from_string(material_text(model) + test_text(type, steps), "m.toml");
  ConfigSection material = config.section("material");
  ConfigSection integration = config.section_or_empty("integration");
  Setup s;
  s.model = make_model(material, integration);
  s.program = read_test_program(config);
  config.reject_unknown();
  return s;
}

double worst_error(const std::vector<MaterialState>& a, const std::vector<MaterialState>& b,
                   int stride = 1) {
  double worst = 0.0;
  for (std::size_t r = 0; r < a.size(); ++r) {
    worst = std::max(worst, relative_stress_error(a[r].stress, b[r * stride].stress, kScale));
  }
  return worst;
}

// Largest deviation of the stress-controlled components (in the control basis) from their
// prescribed values, relative to max(|prescribed|, stress scale), over the states of a
// single-stage standard test. The prescribed values ramp linearly over the steps.
double prescribed_stress_error(const TestProgram& program,
                               const std::vector<MaterialState>& states) {
  const Stage& stage = program.stages.front();
  const Segment segment =
      begin_segment(stage, Vector6::Zero(), program.initial_stress, program.initial_suction);
  double worst = 0.0;
  for (std::size_t r = 0; r < states.size(); ++r) {
    const Vector6 in_basis = segment.basis * states[r].stress;
    const double position = static_cast<double>(r) / segment.steps;
    for (int i = 0; i < 6; ++i) {
      if (segment.control[i] != Control::stress) continue;
      const double target = segment.start(i) + (segment.end(i) - segment.start(i)) * position;
      worst = std::max(
          worst, std::abs(in_basis(i) - target) / std::max(std::abs(target), program.stress_scale));
    }
  }
  return worst;
}

// Exact combinations (see the header comment).
bool exact(const std::string& model, const std::string& type) {
  if (model == "linear-elastic" || type == "isotropic") return true;
  if (model == "von-mises-perzyna") return false;
  if (model == "drucker-prager") return type != "biaxial" && type != "simple-shear";
  return type != "simple-shear";  // the Mohr-Coulomb family
}
}  // namespace

TEST_CASE(
    "reference matrix: self-error below 1e-8 and first-order return mapping on every "
    "standard test and model",
    "[driver][reference][matrix]") {
  const auto started = std::chrono::steady_clock::now();
  for (const char* model_name : kModels) {
    for (const char* type : kTests) {
      INFO(model_name << " / " << type);
      const Setup fine = setup(model_name, type, 400);
      const MaterialState initial = initial_state(*fine.model, fine.program);
      const ReferenceRun reference = run_reference(*fine.model, fine.program, initial, 1e-10);
      const ReferenceRun tight = run_reference(*fine.model, fine.program, initial, 1e-12);
      INFO(reference.failure << tight.failure);
      CHECK(reference.ok);
      CHECK(tight.ok);
      if (!reference.ok || !tight.ok) {
        std::cout << "matrix " << model_name << " " << type << " FAILED " << reference.failure
                  << " | " << tight.failure << "\n";
        continue;
      }
      const double self = worst_error(reference.states, tight.states);
      CHECK(prescribed_stress_error(fine.program, reference.states) < 1e-10);
      CHECK(prescribed_stress_error(fine.program, tight.states) < 1e-10);
      CHECK(self < 1e-8);
      double errors[3];
      int k = 0;
      for (int steps : {100, 200, 400}) {
        const Setup s = setup(model_name, type, steps);
        const DriveRun run = run_scheme(*s.model, s.program);
        REQUIRE_FALSE(run.failed);
        std::vector<MaterialState> states;
        for (const DriveRow& row : run.rows) states.push_back(row.state);
        errors[k++] = worst_error(states, reference.states, 400 / steps);
        // Mixed control holds the prescribed stresses at every step (issue #5).
        CHECK(prescribed_stress_error(s.program, states) < 1e-10);
      }
      const double order = std::log(errors[0] / errors[2]) / std::log(4.0);
      std::cout << "matrix " << model_name << " " << type << " self " << self << " errors "
                << errors[0] << " " << errors[1] << " " << errors[2] << " order " << order
                << " events " << reference.events << " " << tight.events << "\n";
      if (exact(model_name, type)) {
        CHECK(errors[2] < 1e-8);
      } else {
        CHECK(order > 0.8);
        CHECK(order < 1.3);
      }
    }
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  std::cout << "matrix wall time " << seconds << " s\n";
}

TEST_CASE(
    "reference matrix: a table with ramping stresses holds them at every step while "
    "softening",
    "[driver][reference][matrix][mixed]") {
  // sig_xx and sig_zz ramp (different rates) while eps_yy drives the softening Mohr-Coulomb
  // model through its peak; the lateral stresses interpolate linearly between rows.
  const std::string table =
      write_temporary("ramping-stress-table.csv",
                      "time,sig_xx,eps_yy,sig_zz,eps_yz,eps_xz,eps_xy\n0,-100e3,0,-100e3,0,0,0\n"
                      "0.5,-120e3,-0.015,-110e3,0,0,0\n1.0,-130e3,-0.03,-105e3,0,0,0\n");
  const double times[] = {0.0, 0.5, 1.0};
  const double xx[] = {-100e3, -120e3, -130e3}, zz[] = {-100e3, -110e3, -105e3};
  const auto prescribed = [&](double time, const double* values) {
    const int row = time <= 0.5 ? 0 : 1;
    const double fraction = (time - times[row]) / (times[row + 1] - times[row]);
    return values[row] + (values[row + 1] - values[row]) * fraction;
  };
  const DriveCase tabled =
      drive_case(material_text("mohr-coulomb-softening") + "[test]\ntype = \"table\"\nfile = \"" +
                     table + "\"\nsteps_per_row = 50\nconfining_stress = 100e3\n",
                 "table.toml");
  const auto& model = tabled.model;
  const TestProgram& program = tabled.program;
  const DriveRun run = run_scheme(*model, program);
  REQUIRE_FALSE(run.failed);
  const ReferenceRun reference =
      run_reference(*model, program, initial_state(*model, program), 1e-10);
  INFO(reference.failure);
  REQUIRE(reference.ok);
  REQUIRE(reference.states.size() == run.rows.size());
  CHECK(run.rows.back().state.internal[0] > 0.0);  // the path is plastic
  double worst_driver = 0.0, worst_reference = 0.0;
  for (std::size_t r = 0; r < run.rows.size(); ++r) {
    const double time = run.rows[r].time;
    const double target_xx = prescribed(time, xx), target_zz = prescribed(time, zz);
    const Vector6 driver = components_from_mandel(run.rows[r].state.stress);
    const Vector6 ref = components_from_mandel(reference.states[r].stress);
    worst_driver = std::max({worst_driver, std::abs(driver(0) - target_xx) / -target_xx,
                             std::abs(driver(2) - target_zz) / -target_zz});
    worst_reference = std::max({worst_reference, std::abs(ref(0) - target_xx) / -target_xx,
                                std::abs(ref(2) - target_zz) / -target_zz});
  }
  INFO("driver " << worst_driver << " reference " << worst_reference);
  CHECK(worst_driver < 1e-10);
  CHECK(worst_reference < 1e-10);
}
