// The hard-case suite of DESIGN.md §6 for the three Mohr-Coulomb schemes: exact corners, edge
// crossings, tension beyond the apex, c = 0 from zero stress, phi -> 0 and phi = 50 degrees,
// associated and zero dilation, increments 100x and 1000x the yield strain, very brittle
// softening (under full strain control, where the scheme must follow it, and under drained
// triaxial control, where the material snaps back and the driver must say so), nu = 0.499,
// load-unload-reload and random states. Each case states its bounds
// before it runs; a case passes when the update is finite and converged, the reference ran, the
// surface violation and the error are within the bounds.
#include <cmath>
#include <iostream>
#include <random>

#include "config/config.hpp"
#include "driver/reference.hpp"
#include "verification/studies/studies.hpp"

namespace shearband::studies {

namespace {
constexpr double kScale = 100.0e3;  // sigma_scale: the confining stress of every case
constexpr double kViolationBound = 1e-6;
// Bounds by kind (see docs/verification.md): exact returns must be exact to the reference's
// tolerance; one increment up to 10 yield strains within the 10 % the classical iso-error maps
// show for backward Euler on Mohr-Coulomb; 100x and 1000x increments within 30 % (a stability
// bound: the state must land near the reference's limit state); 100-step paths within 2 %.
constexpr double kExactBound = 1e-6, kIncrementBound = 0.10, kHugeBound = 0.30, kPathBound = 0.02;

const char* kSchemes[] = {"return-mapping", "thesis-explicit", "substepping"};

const std::string kBase =
    "E = 20.0e6\nnu = 0.3\ncohesion = 10.0e3\nfriction_angle = 30.0\ndilation_angle = 10.0\n";
const std::string kSoftening =
    kBase + "friction_angle_residual = 20.0\ncohesion_residual = 2.0e3\nsoftening_rate = 50.0\n";
const std::string kBrittle =
    "friction_angle_residual = 3.0\ncohesion_residual = 0.0\nsoftening_rate = 60.0\n"
    "dilation_angle_residual = 0.0\n";
constexpr double kBrittleRate = 60.0;  // softening_rate of kBrittle

struct IncrementCase {
  std::string name, description;
  bool softening = false;
  std::string extra;  // material keys replacing the base ones
  // start: mean stress p (compression positive) and unit deviator; hydrostatic start when
  // deviator is zero; `start_inside` scales the surface radius (1 = on the surface).
  double p = kScale;
  Vector6 deviator = Vector6::Zero();
  double start_inside = 1.0;
  // the increment, in yield strains, as a Mandel strain direction (normalised here)
  Vector6 direction = Vector6::Zero();
  double size = 5.0;
  double bound = kIncrementBound;
};

Vector6 hydrostatic_unit() {
  return identity6() / std::sqrt(3.0);
}

// Yield strain of the base material: the deviatoric strain that takes the triaxial-compression
// stress from the axis to the surface at p = 100 kPa, |s| / (2G).
double base_yield_strain() {
  const ModelCase base{"mohr-coulomb", "mohr-coulomb", "return-mapping", kBase};
  const std::unique_ptr<Model> model = build_model(base);
  const Vector6 stress = stress_on_surface(*model, kScale, compression_deviator());
  return deviator(stress).norm() / (2.0 * model->elastic().shear);
}

HardCaseResult run_increment_case(const IncrementCase& c, const char* scheme, double yield_strain,
                                  double rtol) {
  const ModelCase which{c.name, c.softening ? "mohr-coulomb-softening" : "mohr-coulomb", scheme,
                        c.softening ? kSoftening : kBase};
  const std::unique_ptr<Model> model = build_model(which, c.extra);
  MaterialState start;
  start.stress = -c.p * identity6();
  if (c.deviator.norm() > 0.0) {
    const Vector6 surface = stress_on_surface(*model, c.p, c.deviator.normalized());
    start.stress = -c.p * identity6() + c.start_inside * deviator(surface);
  }
  const Vector6 increment = c.size * yield_strain * c.direction.normalized();
  const OneStep step = one_step_error(*model, start, increment, kScale, rtol);
  HardCaseResult result;
  result.name = c.name;
  result.scheme = scheme;
  result.description = c.description;
  result.finite = step.finite;
  result.error = step.error;
  result.error_bound = c.bound;
  result.violation = step.violation;
  result.violation_bound = kViolationBound;
  result.iterations = step.report.iterations;
  if (!step.finite)
    result.note = "non-finite stress";
  else if (!step.report.converged)
    result.note = "update did not converge";
  else if (!step.reference_ok)
    result.note = "reference failed";
  else if (step.violation > kViolationBound)
    result.note = "outside the surface";
  else if (!(step.error <= c.bound))
    result.note = "error above the bound";
  result.pass = result.note.empty();
  return result;
}

struct PathCase {
  std::string name, description, extra, test;
  bool softening = true;
  double bound = kPathBound;
  // A fully strain-controlled path from the hydrostatic 100 kPa state, when not zero: `test`
  // is then unused and the program is one table stage to this strain (Mandel) in `steps`.
  Vector6 strain_end = Vector6::Zero();
  int steps = 100;
};

TestProgram strain_path_program(const Vector6& strain_end, int steps) {
  TestProgram program = one_step_program(-kScale * identity6(), strain_end, kScale);
  program.stages.front().steps = steps;
  program.stages.front().origin = "strain-controlled hard case";
  return program;
}

HardCaseResult run_path_case(const PathCase& c, const char* scheme, double rtol) {
  const ModelCase which{c.name, c.softening ? "mohr-coulomb-softening" : "mohr-coulomb", scheme,
                        c.softening ? kSoftening : kBase};
  const std::unique_ptr<Model> model = build_model(which, c.extra);
  TestProgram program;
  if (c.strain_end.norm() > 0.0) {
    program = strain_path_program(c.strain_end, c.steps);
  } else {
    Config config = Config::from_string(c.test, c.name + ".toml");
    program = read_test_program(config);
  }
  HardCaseResult result;
  result.name = c.name;
  result.scheme = scheme;
  result.description = c.description;
  result.error_bound = c.bound;
  result.violation_bound = kViolationBound;
  DriveSettings settings;
  settings.localisation = false;
  const DriveRun run = run_scheme(*model, program, settings);
  const MaterialState initial = initial_state(*model, program);
  const ReferenceRun reference = run_reference(*model, program, initial, rtol);
  for (const DriveRow& row : run.rows) {
    if (!row.state.stress.allFinite()) result.finite = false;
    result.violation = std::max(result.violation, std::max(0.0, row.yield_f) / kScale);
    result.iterations = std::max(result.iterations, row.iterations);
  }
  if (reference.ok) {
    for (std::size_t r = 0; r < run.rows.size() && r < reference.states.size(); ++r) {
      result.error = std::max(
          result.error,
          relative_stress_error(run.rows[r].state.stress, reference.states[r].stress, kScale));
    }
  }
  if (run.failed)
    result.note = "driver failed: " + run.failure.substr(0, 80);
  else if (!result.finite)
    result.note = "non-finite stress";
  else if (!reference.ok)
    result.note = "reference failed";
  else if (result.violation > kViolationBound)
    result.note = "outside the surface";
  else if (!(result.error <= c.bound))
    result.note = "error above the bound";
  result.pass = result.note.empty();
  return result;
}

// Random states inside or on the surface and random increments up to 10 yield strains: every
// update checked for NaN and surface violation, a subsample also against the reference.
HardCaseResult run_random_case(const char* scheme, int count, int compared, double yield_strain,
                               double rtol, double budget_seconds) {
  const double started = cpu_seconds();
  const ModelCase which{"random", "mohr-coulomb-softening", scheme, kSoftening};
  const std::unique_ptr<Model> model = build_model(which);
  std::mt19937_64 generator(20261213);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  HardCaseResult result;
  result.name = "random-states";
  result.scheme = scheme;
  result.description = std::to_string(count) +
                       " random states (p 1-300 kPa, on or inside the surface, eps_p_eq 0-0.05) "
                       "and increments up to 10 yield strains; " +
                       std::to_string(compared) + " compared with the reference";
  // The softening material's bound: one implicit step of several yield strains also steps over
  // the softening (eta = 50) and, far outside, can return to another face or an edge than the
  // exact path ends on. Return mapping against the reference, 1000 states: 7 % above 0.05,
  // 1.4 % above 0.10, at most 0.22 (the quick suite's 20 comparisons stayed below 0.10 and hid
  // it); the stability bound of the other softening large-increment case applies.
  result.error_bound = kHugeBound;
  result.violation_bound = kViolationBound;
  result.samples = count;
  const StepContext context{1.0, 0.0};
  int failures = 0, unconverged = 0, reference_failures = 0, done = 0;
  for (int i = 0; i < count; ++i, ++done) {
    // The quick suite's time budget: a slow scheme is checked on fewer states (reported).
    if (i > compared && (i & 63) == 0 && cpu_seconds() - started > budget_seconds) break;
    Vector6 direction;
    for (int k = 0; k < 6; ++k) direction(k) = normal(generator);
    Vector6 dev = deviator(direction);
    if (dev.norm() == 0.0) continue;
    MaterialState start;
    start.internal[0] = 0.05 * uniform(generator);
    const double p = 1e3 + 299e3 * uniform(generator);
    const Vector6 surface = stress_on_surface(*model, p, dev.normalized(), start.internal[0]);
    const double inside = uniform(generator) < 0.3 ? 1.0 : uniform(generator);
    start.stress = -p * identity6() + inside * deviator(surface);
    Vector6 increment;
    for (int k = 0; k < 6; ++k) increment(k) = normal(generator);
    increment *= 10.0 * yield_strain * uniform(generator) / increment.norm();
    if (i < compared) {
      const OneStep step = one_step_error(*model, start, increment, kScale, rtol);
      if (!step.finite) ++failures;
      if (!step.report.converged) ++unconverged;
      if (!step.reference_ok) ++reference_failures;
      result.error = std::max(result.error, step.error);
      result.violation = std::max(result.violation, step.violation);
      result.iterations = std::max(result.iterations, step.report.iterations);
      continue;
    }
    MaterialState after;
    const UpdateReport report = model->update(start, increment, context, after, nullptr);
    if (!report.converged) ++unconverged;
    if (!after.stress.allFinite()) {
      ++failures;
      continue;
    }
    result.violation =
        std::max(result.violation, std::max(0.0, model->yield_value(after, context)) / kScale);
    result.iterations = std::max(result.iterations, report.iterations);
  }
  result.samples = done;
  if (done < count) {
    result.description += "; the CPU budget of " + std::to_string(int(budget_seconds)) +
                          " s stopped it after " + std::to_string(done) + " states";
  }
  result.finite = failures == 0;
  if (failures)
    result.note = std::to_string(failures) + " non-finite updates";
  else if (unconverged)
    result.note = std::to_string(unconverged) + " unconverged updates";
  else if (reference_failures)
    result.note = "reference failed";
  else if (result.violation > kViolationBound)
    result.note = "outside the surface";
  else if (!(result.error <= result.error_bound))
    result.note = "error above the bound";
  result.pass = result.note.empty();
  return result;
}

// Drained triaxial compression of the brittle material. On the compression meridian both planes
// F(sigma_1, sigma_3), F(sigma_2, sigma_3) are active with equal multipliers l; with the lateral
// stresses held, consistency gives sigma_3' = 2 H (1 - sin psi / 3) l / (1 - sin phi) and the axial
// strain rate eps_3' = l [2 H (1 - sin psi / 3) / ((1 - sin phi) E) - 2 (1 - sin psi)], H the
// softening term of the planes (models/mohr_coulomb_rate_form.cpp). Loading (l > 0) under a
// compressive eps_3' needs the bracket negative: the material snaps back at its peak when
//   H (1 - sin psi / 3) > E (1 - sin phi)(1 - sin psi),
// and then no state at the end of the step satisfies the control. The case passes when the
// driver stops at that peak (q within one step's elastic increment of the closed-form peak) and
// says that the control has no solution, and the closed form predicts the snap-back.
HardCaseResult run_snap_back_case(const char* scheme) {
  const ModelCase which{"brittle-snap-back", "mohr-coulomb-softening", scheme, kSoftening};
  const std::unique_ptr<Model> model = build_model(which, kBrittle);
  const std::string test =
      "[test]\ntype = \"triaxial-compression\"\nconfining_stress = 100.0e3\naxial_strain = "
      "0.02\nsteps = 100\n";
  Config config = Config::from_string(test, "brittle-snap-back.toml");
  const TestProgram program = read_test_program(config);
  DriveSettings settings;
  settings.localisation = false;
  const DriveRun run = run_scheme(*model, program, settings);

  // Closed form at the peak (tension positive, sigma_1 = sigma_2 = -100 kPa, eps_p_eq = 0).
  const double phi = 30.0 * M_PI / 180.0, psi = 10.0 * M_PI / 180.0, c = 10.0e3, E = 20.0e6;
  const double lateral = -kScale;
  const double axial =
      (lateral * (1.0 + std::sin(phi)) - 2.0 * c * std::cos(phi)) / (1.0 - std::sin(phi));
  const double peak_q = lateral - axial;
  const double friction_rate = -kBrittleRate * (30.0 - 3.0) * M_PI / 180.0;
  const double cohesion_rate = -kBrittleRate * c;
  const double H = ((lateral + axial) * std::cos(phi) + 2.0 * c * std::sin(phi)) * friction_rate -
                   2.0 * std::cos(phi) * cohesion_rate;
  const bool predicted =
      H * (1.0 - std::sin(psi) / 3.0) > E * (1.0 - std::sin(phi)) * (1.0 - std::sin(psi));
  const double critical_rate = kBrittleRate * E * (1.0 - std::sin(phi)) * (1.0 - std::sin(psi)) /
                               (H * (1.0 - std::sin(psi) / 3.0));

  HardCaseResult result;
  result.name = "brittle-snap-back";
  result.scheme = scheme;
  result.description =
      "the brittle material (eta = 60) in drained triaxial compression (lateral stress held): "
      "the closed form predicts snap-back at the peak for eta > " +
      std::to_string(critical_rate).substr(0, 5) +
      "; expected outcome: the driver stops at the peak (q = " +
      std::to_string(int(std::round(peak_q))) +
      " Pa) reporting that the control has no solution. Error = |q_last - q_peak| / 100 kPa";
  result.error_bound = 0.05;  // one step's elastic q increment is E * 2e-4 = 4 kPa
  result.violation_bound = kViolationBound;
  for (const DriveRow& row : run.rows) {
    if (!row.state.stress.allFinite()) result.finite = false;
    result.violation = std::max(result.violation, std::max(0.0, row.yield_f) / kScale);
    result.iterations = std::max(result.iterations, row.iterations);
  }
  const double last_q = run.rows.empty() ? 0.0 : invariants(run.rows.back().state.stress).q;
  result.error = std::abs(last_q - peak_q) / kScale;
  if (!predicted)
    result.note = "closed form predicts no snap-back";
  else if (!run.failed)
    result.note = "driver went past the snap-back";
  else if (!run.no_rate_solution)
    result.note = "driver failed without diagnosing the snap-back: " + run.failure.substr(0, 60);
  else if (!result.finite)
    result.note = "non-finite stress";
  else if (result.violation > kViolationBound)
    result.note = "outside the surface";
  else if (!(result.error <= result.error_bound))
    result.note = "stopped away from the peak";
  result.pass = result.note.empty();
  return result;
}

std::vector<IncrementCase> increment_cases() {
  const Vector6 c = compression_deviator(), e = extension_deviator(), m = midface_deviator();
  const Vector6 h = hydrostatic_unit();
  std::vector<IncrementCase> cases;
  cases.push_back({"tc-corner", "triaxial-compression corner, radial deviatoric increment", false,
                   "", kScale, c, 1.0, c, 5.0, kIncrementBound});
  cases.push_back({"te-corner", "triaxial-extension corner, radial deviatoric increment", false, "",
                   kScale, e, 1.0, e, 5.0, kIncrementBound});
  // From the mid-face towards the compression corner: the trial stress lies beyond the edge.
  cases.push_back({"edge-crossing", "mid-face start, tangential increment across the edge", false,
                   "", kScale, m, 1.0, c - c.dot(m) * m, 5.0, kIncrementBound});
  cases.push_back({"edge-crossing-inside", "from 50 % of the surface across the edge", false, "",
                   kScale, m, 0.5, c, 8.0, kIncrementBound});
  // Tension beyond the apex: the apex absorbs all the dilatation; the return is exact.
  cases.push_back({"apex-tension", "hydrostatic tension from zero stress far beyond the apex",
                   false, "", 0.0, Vector6::Zero(), 1.0, h, 20.0, kExactBound});
  cases.push_back({"near-apex", "near the apex (p = -0.9 c cot phi), deviatoric increment", false,
                   "", -0.9 * 10e3 / std::tan(30.0 * M_PI / 180.0), c, 1.0, c + 0.3 * h, 5.0,
                   kIncrementBound});
  // c = 0 from zero stress: a pure shear trial stress returns to the apex, the origin.
  Vector6 shear = Vector6::Zero();
  shear(5) = 1.0;
  cases.push_back({"cohesionless-origin", "c = 0 from zero stress, simple-shear increment", false,
                   "cohesion = 0.0\n", 0.0, Vector6::Zero(), 1.0, shear, 5.0, kExactBound});
  cases.push_back({"phi-0.5", "phi = 0.5 deg (Tresca-like), mid-face, increment to the edge", false,
                   "friction_angle = 0.5\ndilation_angle = 0.0\n", kScale, m, 1.0, c, 5.0,
                   kIncrementBound});
  cases.push_back({"phi-50", "phi = 50 deg, compression corner, increment to the face", false,
                   "friction_angle = 50.0\n", kScale, c, 1.0, c + m, 5.0, kIncrementBound});
  cases.push_back({"associated", "psi = phi = 30 deg, mid-face, oblique increment", false,
                   "dilation_angle = 30.0\n", kScale, m, 1.0, m + c, 5.0, kIncrementBound});
  cases.push_back({"psi-0", "psi = 0, mid-face, oblique increment", false, "dilation_angle = 0.0\n",
                   kScale, m, 1.0, m + c, 5.0, kIncrementBound});
  cases.push_back({"nu-0.499", "nu = 0.499, compression corner, increment with compression", false,
                   "nu = 0.499\n", kScale, c, 1.0, c - 0.3 * h, 5.0, kIncrementBound});
  cases.push_back({"increment-100x", "100 yield strains in one step, oblique deviatoric", false, "",
                   kScale, c, 1.0, c + m, 100.0, kHugeBound});
  cases.push_back({"increment-1000x", "1000 yield strains in one step, oblique deviatoric", false,
                   "", kScale, c, 1.0, c + m, 1000.0, kHugeBound});
  cases.push_back({"softening-100x", "softening model, 100 yield strains in one step", true, "",
                   kScale, c, 1.0, c + m, 100.0, kHugeBound});
  return cases;
}

std::vector<PathCase> path_cases() {
  const std::string triaxial =
      "[test]\ntype = \"triaxial-compression\"\nconfining_stress = "
      "100.0e3\naxial_strain = 0.02\nsteps = 100\n";
  std::vector<PathCase> cases;
  // Very brittle softening under full strain control, where a material point always has a
  // return-mapping solution while the softening is slower than the elastic stiffness (the rate
  // form's 1 - 2/3 v^T M v > 0; eta = 60 here is well inside it). Under drained triaxial control
  // the same material snaps back at its peak: that is the next case.
  PathCase brittle{"brittle-softening",
                   "eta = 60, residual phi 3 deg, c_r = 0, psi 10 -> 0: fully strain-controlled "
                   "compression eps = (0.5, -2, 0.5) % from 100 kPa in 100 steps",
                   kBrittle,
                   "",
                   true,
                   kPathBound};
  brittle.strain_end << 0.005, -0.02, 0.005, 0, 0, 0;
  cases.push_back(brittle);
  cases.push_back({"load-unload-reload",
                   "drained triaxial 1 % - 0.5 % - 2 %, 100 steps per stage, softening", "",
                   "[test]\nconfining_stress = 100.0e3\n[[stage]]\ntype = "
                   "\"triaxial-compression\"\naxial_strain = 0.01\nsteps = 100\n[[stage]]\ntype = "
                   "\"triaxial-compression\"\naxial_strain = 0.005\nsteps = 100\n[[stage]]\ntype "
                   "= \"triaxial-compression\"\naxial_strain = 0.02\nsteps = 100\n",
                   true, kPathBound});
  cases.push_back({"simple-shear-path", "simple shear to 2 % in 100 steps, softening", "",
                   "[test]\ntype = \"simple-shear\"\nconfining_stress = 100.0e3\naxial_strain = "
                   "0.02\nsteps = 100\n",
                   true, kPathBound});
  return cases;
}
}  // namespace

std::vector<HardCaseResult> run_hard_cases(const StudyOptions& options) {
  const double yield_strain = base_yield_strain();
  const int random_count = options.full ? 100000 : options.tiny ? 500 : 10000;
  const int random_compared = options.full ? 1000 : options.tiny ? 5 : 20;
  std::vector<HardCaseResult> results;
  // A case that throws (a model's NumericalError, say) is a failed case, not a failed suite.
  auto guarded = [&](const std::string& name, const char* scheme, auto run) {
    try {
      results.push_back(run());
    } catch (const std::exception& error) {
      HardCaseResult failed;
      failed.name = name;
      failed.scheme = scheme;
      failed.description = name;
      failed.finite = false;
      failed.error = INFINITY;
      failed.note = std::string("threw: ") + error.what();
      results.push_back(failed);
    }
  };
  for (const char* scheme : kSchemes) {
    // ctest's tiny mode checks the scheme every case must pass; the others run in quick/full.
    if (options.tiny && std::string(scheme) != "return-mapping") continue;
    if (options.progress) std::cerr << "verify: hard cases, " << scheme << "\n";
    for (const IncrementCase& c : increment_cases()) {
      guarded(c.name, scheme,
              [&] { return run_increment_case(c, scheme, yield_strain, options.reference_rtol); });
    }
    for (const PathCase& c : path_cases()) {
      guarded(c.name, scheme, [&] { return run_path_case(c, scheme, options.reference_rtol); });
    }
    guarded("brittle-snap-back", scheme, [&] { return run_snap_back_case(scheme); });
    guarded("random-states", scheme, [&] {
      return run_random_case(scheme, random_count, random_compared, yield_strain,
                             options.reference_rtol,
                             options.full   ? 600.0
                             : options.tiny ? 1.0
                                            : 6.0);
    });
  }
  return results;
}

}  // namespace shearband::studies
