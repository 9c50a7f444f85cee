// The verification studies (verification/studies): iso-error of one increment, the fitted order
// of backward Euler, the hard-case suite with return mapping, and the report's numbers read back
// from its CSVs and report.md. Runs the studies in their "tiny" mode so ctest stays fast.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "verification/studies/studies.hpp"

using namespace shearband;
using namespace shearband::studies;

namespace {
const std::string kDruckerPrager =
    "E = 20.0e6\nnu = 0.3\nfriction_coefficient = 0.6\ndilatancy_coefficient = 0.2\nstrength = "
    "20.0e3\nhardening_modulus = 0.0\n";
const std::string kMohrCoulomb =
    "E = 20.0e6\nnu = 0.3\ncohesion = 10.0e3\nfriction_angle = 30.0\ndilation_angle = 10.0\n";

std::vector<std::vector<std::string>> read_csv(const std::string& path) {
  std::ifstream file(path);
  REQUIRE(file.good());
  std::vector<std::vector<std::string>> rows;
  std::string line;
  std::getline(file, line);  // header
  while (std::getline(file, line)) {
    if (line.empty()) continue;
    std::vector<std::string> fields;
    std::stringstream stream(line);
    std::string field;
    while (std::getline(stream, field, ',')) fields.push_back(field);
    rows.push_back(fields);
  }
  return rows;
}

StudyOptions tiny() {
  StudyOptions options;
  options.tiny = true;
  options.progress = false;
  return options;
}
}  // namespace

TEST_CASE("studies: start points lie on the surface at the intended Lode angles", "[studies]") {
  const auto model = build_model({"mc", "mohr-coulomb", "return-mapping", kMohrCoulomb});
  // Eq 3.56: theta = 60 deg on the compression meridian, 0 on the extension one.
  const struct {
    Vector6 deviator;
    double lode_degrees;
  } starts[] = {
      {compression_deviator(), 60.0}, {extension_deviator(), 0.0}, {midface_deviator(), 30.0}};
  for (const auto& start : starts) {
    MaterialState state;
    state.stress = stress_on_surface(*model, 100e3, start.deviator);
    CHECK(std::abs(model->yield_value(state, StepContext{})) < 1e-8 * 100e3);
    CHECK(invariants(state.stress).lode * 180.0 / M_PI == Approx(start.lode_degrees).margin(1e-6));
    CHECK(invariants(state.stress).p == Approx(100e3));
  }
}

TEST_CASE("studies: iso-error is zero at zero increment and grows along a ray", "[studies]") {
  // Drucker-Prager: its cone is curved in the deviatoric plane, so backward Euler is not exact
  // for a turning increment (on a plane Mohr-Coulomb face it is, for perfect plasticity).
  const auto model = build_model({"dp", "drucker-prager", "", kDruckerPrager});
  IsoErrorMap map;
  map.kind = "deviatoric";
  MaterialState start;
  start.stress = stress_on_surface(*model, 100e3, compression_deviator());
  map.yield_strain = deviator(start.stress).norm() / (2.0 * model->elastic().shear);
  const double scale = start.stress.norm();
  // The ray a = b from the compression start: plastic from the first size. Far out the error
  // falls again, as scheme and reference approach the same limit state.
  double previous = -1.0;
  for (double size : {0.0, 0.25, 0.5, 1.0, 2.0}) {  // below the peak near 2.5 yield strains
    const OneStep step = one_step_error(
        *model, start, iso_error_increment(map, start.stress, size, size), scale, 1e-10);
    REQUIRE(step.reference_ok);
    INFO("size " << size << " error " << step.error);
    if (size == 0.0) {
      CHECK(step.error < 1e-12);
    } else {
      CHECK(step.error > previous);
    }
    previous = step.error;
  }
  CHECK(previous > 1e-4);  // backward Euler is not exact for a turning increment
}

TEST_CASE("studies: return mapping converges at first order on the softening shear path",
          "[studies]") {
  // Backward Euler is first-order accurate (Simo & Hughes 1998, section 3.3); the softening
  // simple-shear path turns the stress smoothly (on a radial triaxial path the return of the
  // linear cone is exact), so the fitted slope of log error against log step size must be near 1.
  StudyOptions options = tiny();
  options.step_counts = {50, 100, 200, 400};
  options.only_path = "simple-shear";
  for (const char* label : {"drucker-prager/return-mapping"}) {
    options.only_label = label;
    const std::vector<WorkSeries> series = run_work_precision(options);
    REQUIRE(series.size() == 1);
    INFO(label);
    REQUIRE(series[0].fitted_points >= 3);
    CHECK(std::abs(series[0].order - 1.0) < 0.2);
  }
}

TEST_CASE("studies: substepping error tracks its tolerance on the strain-controlled path",
          "[studies][substepping]") {
  // Error-controlled substepping (Sloan, Abbo & Sheng 2001): the local error of each substep is
  // kept below the tolerance, so the error of a run against the CVODE reference must scale with
  // the tolerance and not with the step count. Bounds: within [0.01, 10] x tolerance, and at
  // least 30x smaller for a 100x smaller tolerance (measured ratios 0.06-0.6).
  StudyOptions options = tiny();
  options.step_counts = {10, 20};
  options.only_path = "strain-path";
  struct Sweep {
    const char* base;
    std::vector<double> tolerances;
  };
  const Sweep sweeps[] = {{"mohr-coulomb/substepping", {1e-4, 1e-6, 1e-8}}};
  for (const Sweep& sweep : sweeps) {
    std::vector<double> errors;
    for (double tolerance : sweep.tolerances) {
      char label[96];
      if (tolerance == 1e-8) {
        std::snprintf(label, sizeof label, "%s", sweep.base);  // the default tolerance
      } else {
        std::snprintf(label, sizeof label, "%s tol %g", sweep.base, tolerance);
      }
      options.only_label = label;
      const std::vector<WorkSeries> series = run_work_precision(options);
      REQUIRE(series.size() == 1);
      for (const WorkPoint& point : series[0].points) {
        INFO(label << " at " << point.steps << " steps: error " << point.error);
        REQUIRE_FALSE(point.failed);
        CHECK(point.error <= 10.0 * tolerance);
        CHECK(point.error >= 0.01 * tolerance);
      }
      CHECK(series[0].agrees);
      errors.push_back(series[0].points.back().error);
    }
    for (std::size_t k = 0; k + 1 < errors.size(); ++k) {
      const double ratio = sweep.tolerances[k] / sweep.tolerances[k + 1];
      INFO(sweep.base << ": errors " << errors[k] << " -> " << errors[k + 1]);
      CHECK(errors[k] / errors[k + 1] >= 0.3 * ratio);
    }
  }
}

TEST_CASE("studies: substepping error of one softening increment tracks its tolerance",
          "[studies][substepping]") {
  // One increment of 30 yield strains with shear from the hydrostatic 100 kPa state, softening
  // model, against the CVODE integration of the same increment: errors must fall with the
  // tolerance, within [0.001, 10] x tolerance and at least 30x per 100x (measured 0.01-0.04 x
  // tolerance, 10x per decade).
  const std::string softening = kMohrCoulomb +
                                "friction_angle_residual = 20.0\ncohesion_residual = 2.0e3\n"
                                "softening_rate = 50.0\n";
  Vector6 increment;
  increment << 0.3, -1.0, 0.1, 0.0, 0.0, 0.5;
  increment *= 0.03;
  MaterialState start;
  start.stress = -100e3 * identity6();
  const double tolerances[] = {1e-4, 1e-6, 1e-8};
  double errors[3];
  for (int k = 0; k < 3; ++k) {
    char integration[64];
    std::snprintf(integration, sizeof integration, "tolerance = %g\n", tolerances[k]);
    const auto model =
        build_model({"mcs", "mohr-coulomb-softening", "substepping", softening, integration});
    const OneStep step = one_step_error(*model, start, increment, 100e3, 1e-12);
    REQUIRE(step.reference_ok);
    REQUIRE(step.report.converged);
    errors[k] = step.error;
    INFO("tolerance " << tolerances[k] << " error " << errors[k]);
    CHECK(errors[k] <= 10.0 * tolerances[k]);
    CHECK(errors[k] >= 1e-3 * tolerances[k]);
  }
  CHECK(errors[0] >= 30.0 * errors[1]);
  CHECK(errors[1] >= 30.0 * errors[2]);
}

TEST_CASE("studies: fit_order recovers a known slope and skips round-off", "[studies]") {
  WorkSeries series;
  series.floor = 1e-12;
  for (int n : {10, 100, 1000, 10000})
    series.points.push_back({n, 3.0 / (double(n) * n), 0.0, false});
  series.points.push_back({100000, 1e-13, 0.0, false});  // below the floor
  fit_order(series, 4);
  CHECK(series.fitted_points == 4);
  CHECK(series.order == Approx(2.0).margin(1e-12));
}

TEST_CASE("studies: every hard case passes with return mapping; report numbers read back",
          "[studies][report]") {
  const StudyOptions options = tiny();
  StudyResults results;
  results.hard = run_hard_cases(options);
  StudyOptions work = options;
  work.only_path = "cyclic";
  work.only_label = "mohr-coulomb/return-mapping";
  results.work = run_work_precision(work);
  results.onset = run_localisation(options);
  StudyOptions maps = options;
  results.maps = run_iso_error(maps);

  int return_mapping = 0;
  for (const HardCaseResult& h : results.hard) {
    if (h.scheme != "return-mapping") continue;
    ++return_mapping;
    INFO(h.name << ": error " << h.error << " violation " << h.violation << " " << h.note);
    // A case whose reference could not run is reported as such (a driver limitation, listed in
    // the report), not as a model failure; every other case must pass.
    if (h.note != "reference failed") CHECK(h.pass);
    CHECK(h.finite);
    CHECK(h.violation <= h.violation_bound);
  }
  CHECK(return_mapping >= 18);

  const std::string directory =
      (std::filesystem::temp_directory_path() / "shearband-studies-test").string();
  std::filesystem::remove_all(directory);
  const std::string report = write_report(results, options, directory);

  const auto hard = read_csv(directory + "/hard_cases.csv");
  REQUIRE(hard.size() == results.hard.size());
  for (std::size_t i = 0; i < hard.size(); ++i) {
    CHECK(hard[i][0] == results.hard[i].name);
    CHECK(hard[i][2] == (results.hard[i].pass ? "1" : "0"));
    if (std::isfinite(results.hard[i].error)) CHECK(std::stod(hard[i][4]) == results.hard[i].error);
  }
  const auto orders = read_csv(directory + "/work_precision_orders.csv");
  REQUIRE(orders.size() == results.work.size());
  for (std::size_t i = 0; i < orders.size(); ++i) {
    CHECK(orders[i][1] == results.work[i].label);
    CHECK(std::stod(orders[i][2]) == results.work[i].order);
    // The report's table shows the same order to three digits.
    if (results.work[i].fitted_points >= 2) {
      char text[32];
      std::snprintf(text, sizeof text, "%.3g", results.work[i].order);
      CHECK(report.find("| " + results.work[i].label + " | " + text + " |") != std::string::npos);
    }
  }
  // Every work-precision point, and the theory and verdict beside each order in report.md.
  for (const WorkSeries& series : results.work) {
    char name[160];
    std::snprintf(name, sizeof name, "%s/work_precision_%s.csv", directory.c_str(),
                  series.path.c_str());
    const auto points = read_csv(name);
    std::size_t matched = 0;
    for (const auto& row : points) {
      if (row[1] != series.label) continue;
      REQUIRE(matched < series.points.size());
      const WorkPoint& point = series.points[matched++];
      CHECK(std::stoi(row[2]) == point.steps);
      CHECK(std::stod(row[3]) == point.error);
      CHECK(std::stod(row[4]) == point.seconds);
    }
    CHECK(matched == series.points.size());
    CHECK(report.find(series.theory + " | " + (series.agrees ? "yes" : "**NO**")) !=
          std::string::npos);
  }
  // Every iso-error map cell and the worst error in the report's table.
  REQUIRE(!results.maps.empty());
  for (const IsoErrorMap& map : results.maps) {
    std::string base = map.label;
    for (char& c : base) {
      if (c == '/' || c == ' ') c = '_';
    }
    const auto cells =
        read_csv(directory + "/iso_error_" + base + "_" + map.start + "_" + map.kind + ".csv");
    REQUIRE(cells.size() == map.axis_a.size() * map.axis_b.size());
    for (std::size_t i = 0; i < map.axis_a.size(); ++i) {
      for (std::size_t j = 0; j < map.axis_b.size(); ++j) {
        const double value = std::stod(cells[i * map.axis_b.size() + j][2]);
        const double expected = map.error[i][j];
        CHECK(((std::isnan(value) && std::isnan(expected)) || value == expected));
      }
    }
    char worst[32];
    std::snprintf(worst, sizeof worst, "%.3g", map.worst);
    CHECK(report.find("| " + map.label + " | " + map.start + " | " + map.kind + " | " + worst +
                      " |") != std::string::npos);
  }
  const auto onset = read_csv(directory + "/localisation.csv");
  REQUIRE(onset.size() == results.onset.size());
  for (std::size_t i = 0; i < onset.size(); ++i) {
    CHECK(std::stoi(onset[i][4]) == results.onset[i].first_detQ);
    CHECK(std::stoi(onset[i][5]) == results.onset[i].first_d2W);
  }
  std::ifstream file(directory + "/report.md");
  std::stringstream on_disk;
  on_disk << file.rdbuf();
  CHECK(on_disk.str() == report);
}
