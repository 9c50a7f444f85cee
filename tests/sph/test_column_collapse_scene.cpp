// The `column-collapse` scene through `shearband sph` at coarse resolution: the summary keys of
// DESIGN.md §4 against the collapse laws, the profile CSV and figure, and a run stopped half way
// by the run loop that resumes to the same summary and history.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "../run_executable.hpp"
#include "config/config.hpp"
#include "scene_test_support.hpp"

using namespace shearband;

namespace {
const std::string kExample =
    std::string(SHEARBAND_SOURCE_DIR) + "/examples/sph/column-collapse.toml";
// 10 mm (200 particles) for 0.6 s: the front has stopped by 0.5 s at 5 mm (docs/validation.md).
const std::vector<std::string> kCoarse = {"sph.spacing=0.01", "loading.duration=0.6",
                                          "output.frames=0"};

std::string contents(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

nlohmann::json summary_in(const std::string& folder) {
  return nlohmann::json::parse(contents(folder + "/summary.json"));
}
}  // namespace

TEST_CASE("column-collapse scene: the Bui et al. (2008) column through shearband sph, resumed") {
  const std::string straight = testing::output_folder("collapse_straight");
  const std::string stopped = testing::output_folder("collapse_stopped");
  std::filesystem::remove_all(straight);
  std::filesystem::remove_all(stopped);
  std::string arguments = "sph " + kExample + " -o " + straight;
  for (const std::string& assignment : kCoarse) arguments += " --set " + assignment;
  const shearband_test::Run run = shearband_test::run(arguments + " 2>/dev/null", false);
  REQUIRE(run.exit_code == 0);
  const nlohmann::json summary = summary_in(straight);
  CHECK(summary["status"] == "finished");
  const double width = 0.2, height = 0.1, dx = 0.01, a = height / width;
  // Lube et al. (2005), Nguyen, Bui & Fukagawa: for a < 0.65 the top of the column is left
  // standing at the wall, H_f = H0 (to one cell).
  CHECK(summary["final_height"].get<double>() == Approx(height).margin(dx));
  CHECK(summary["height_at_wall"].get<double>() == Approx(height).margin(dx));
  // Run-out: the channel laws of docs/slopes.md give Delta L / L0 = 1.2 a (Lube) to 1.8 a
  // (Lajeunesse), 0.6-0.9 for a = 0.5. The run-out grows with refinement (0.75 L0 at 10 mm, 0.97
  // L0 at 5 mm at t = 1 s, docs/slopes.md), so at this spacing only a bracket is asserted: the
  // column spreads past the gate by more than a quarter of its width, and not beyond the upper
  // channel law.
  const double runout = summary["runout"].get<double>();
  CHECK(runout > 0.25 * width);
  CHECK(runout < 1.8 * a * width);
  CHECK(summary["front"].get<double>() == Approx(width + runout).epsilon(1e-12));
  // The front at a thickness, by default H0/5 (docs/slopes.md): where the surface comes down
  // through 20 mm, behind the last particle and past the gate.
  CHECK(summary["runout_thickness"].get<double>() == Approx(height / 5).epsilon(1e-12));
  REQUIRE(summary["front_at_thickness"].is_number());
  const double body = summary["front_at_thickness"].get<double>();
  CHECK(body > width);
  CHECK(body <= summary["front"].get<double>());
  CHECK(summary["runout_at_thickness"].get<double>() == Approx(body - width).margin(1e-12));
  // Mass: the lattice fills the column exactly (rho W H), and no particle is lost.
  CHECK(summary["initial_mass"].get<double>() == Approx(2650.0 * width * height).epsilon(1e-12));
  CHECK(summary["final_mass"] == summary["initial_mass"]);
  // No damping: kinetic + potential + stress work never rises by more than 0.1 % of the
  // potential energy released, and the motion has died out.
  CHECK(summary["energy_rise"].get<double>() <
        1e-3 * summary["released_potential_energy"].get<double>());
  CHECK(summary["final_kinetic_ratio"].get<double>() < 0.01);
  // The profile CSV: one line per column of dx from the wall to the front.
  const std::string profile = contents(straight + "/free_surface_profile.csv");
  REQUIRE(profile.rfind("x,height\n", 0) == 0);
  const long lines = std::count(profile.begin(), profile.end(), '\n') - 1;
  CHECK(lines >= std::lround(width / dx));
  CHECK(lines <= std::lround(summary["front"].get<double>() / dx));
  // On the profile written: every column beyond the crossing is lower than 20 mm, and the
  // column within dx before it is at least that high.
  std::istringstream rows(profile.substr(profile.find('\n') + 1));
  bool high_before = false;
  for (std::string row; std::getline(rows, row);) {
    const double x = std::stod(row.substr(0, row.find(','))),
                 y = std::stod(row.substr(row.find(',') + 1));
    if (x > body) CHECK(y < 0.2 * height);
    if (x <= body && x > body - dx && y >= 0.2 * height) high_before = true;
  }
  CHECK(high_before);

  // The run loop's test stop half way, then --resume: the same summary and history.
  const long steps = summary["steps"].get<long>();
  std::vector<std::string> quiet = kCoarse;
  quiet.push_back("output.plots=false");
  sph::RunOptions options;
  options.directory = stopped;
  options.stop_after_steps = steps / 2 + 3;
  CHECK(testing::run_file(kExample, quiet, options)["status"] == "interrupted");
  options.stop_after_steps = 0;
  options.resume = stopped;
  const nlohmann::json finished = testing::run_file(kExample, quiet, options);
  CHECK(finished["status"] == "finished");
  CHECK(finished["resumed_at_step"].get<long>() == steps / 2 + 3);
  for (const char* key : {"runout", "final_height", "front", "front_at_thickness",
                          "max_displacement", "energy_rise"}) {
    INFO(key);
    CHECK(finished[key].get<double>() == summary[key].get<double>());
  }
  CHECK(contents(stopped + "/history.csv") == contents(straight + "/history.csv"));
  CHECK(contents(stopped + "/free_surface_profile.csv") == profile);
}

namespace {
// The example at 10 mm for its full 1 s, one thread.
const std::vector<std::string> kRest = {"sph.spacing=0.01", "output.frames=0", "output.plots=false",
                                        "run.threads=1"};

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::vector<double> numbers_of(const std::string& line) {
  std::vector<double> values;
  std::istringstream in(line);
  for (std::string cell; std::getline(in, cell, ',');) values.push_back(std::stod(cell));
  return values;
}
}  // namespace

TEST_CASE("column-collapse scene: the run stops at rest with the run-out of the full duration") {
  const std::string resting = testing::output_folder("collapse_rest");
  const std::string full = testing::output_folder("collapse_full");
  std::filesystem::remove_all(resting);
  std::filesystem::remove_all(full);
  sph::RunOptions options;
  options.directory = resting;
  const nlohmann::json rest = testing::run_file(kExample, kRest, options);
  std::vector<std::string> to_the_end = kRest;
  to_the_end.push_back("analysis.stop_at_rest=false");
  options.directory = full;
  const nlohmann::json end = testing::run_file(kExample, to_the_end, options);
  REQUIRE(rest["status"] == "finished");
  REQUIRE(end["status"] == "finished");
  CHECK(end["stop"] == "duration");
  CHECK(end["stop_time"].get<double>() == Approx(1.0).margin(end["time_step"].get<double>()));
  REQUIRE(rest["stop"] == "at rest");
  // The front of this column stops by about 0.6 s (docs/validation.md): the stop comes well
  // before the duration, and after one window past the slump.
  const double stop = rest["stop_time"].get<double>();
  const double window = rest["rest_criterion"]["window"].get<double>();
  CHECK(window == Approx(std::sqrt(0.1 / 9.81)).epsilon(1e-12));  // the default, sqrt(H0 / g)
  CHECK(stop < 0.8);
  CHECK(stop > 0.3 + window);
  CHECK(rest["steps"].get<long>() < end["steps"].get<long>());
  // The measures at the stop are those of the deposit at rest: the full run's, taken at 1 s, to
  // the measure's own noise of one spacing (docs/slopes.md, "Deposit measure").
  const double dx = 0.01;
  CHECK(std::abs(rest["runout"].get<double>() - end["runout"].get<double>()) <= dx);
  CHECK(std::abs(rest["final_height"].get<double>() - end["final_height"].get<double>()) <= dx);
  // Up to the stop both runs are the same run: every history row of the stopped run but its
  // last (the stop's own row) is the full run's row, bit for bit.
  const std::vector<std::string> stopped_rows = lines_of(contents(resting + "/history.csv"));
  const std::vector<std::string> full_rows = lines_of(contents(full + "/history.csv"));
  REQUIRE(stopped_rows.size() > 100);
  REQUIRE(stopped_rows.size() < full_rows.size());
  for (std::size_t k = 0; k + 1 < stopped_rows.size(); ++k) {
    INFO("row " << k);
    REQUIRE(stopped_rows[k] == full_rows[k]);
  }
  CHECK(numbers_of(stopped_rows.back())[0] == Approx(stop).epsilon(1e-10));
  // The criterion read again from the full run's own rows (one every 4 steps): over the window
  // before the stop the kinetic energy stayed within the ratio of its peak so far, and the front
  // within the tolerance of its value at the stop. Columns: time, kinetic, potential, work,
  // front, height.
  const double ratio = rest["rest_criterion"]["kinetic_energy_ratio"].get<double>();
  const double change = rest["rest_criterion"]["deposit_change"].get<double>();
  CHECK(change == Approx(0.5 * dx).epsilon(1e-12));
  double peak = 0.0, front_at_stop = 0.0;
  for (std::size_t k = 1; k < full_rows.size(); ++k) {
    const std::vector<double> row = numbers_of(full_rows[k]);
    if (row[0] <= stop) {
      peak = std::max(peak, row[1]);
      front_at_stop = row[4];
    }
  }
  for (std::size_t k = 1; k < full_rows.size(); ++k) {
    const std::vector<double> row = numbers_of(full_rows[k]);
    if (row[0] < stop - window || row[0] > stop) continue;
    INFO("t = " << row[0]);
    CHECK(row[1] <= ratio * peak);
    CHECK(std::abs(row[4] - front_at_stop) <= 2.0 * change);
  }
  // The profile written at the stop is the stopped run's deposit: as many columns as its front.
  const std::string profile = contents(resting + "/free_surface_profile.csv");
  const long columns = std::count(profile.begin(), profile.end(), '\n') - 1;
  CHECK(columns <= std::lround(rest["front"].get<double>() / dx));

  // Two threads (ctest: OMP_WAIT_POLICY=passive) stop at the same step with the same bytes.
  const std::string two = testing::output_folder("collapse_rest_two_threads");
  std::filesystem::remove_all(two);
  std::vector<std::string> two_threads = kRest;
  two_threads.back() = "run.threads=2";
  options.directory = two;
  const nlohmann::json parallel = testing::run_file(kExample, two_threads, options);
  CHECK(parallel["stop_time"] == rest["stop_time"]);
  CHECK(contents(two + "/history.csv") == contents(resting + "/history.csv"));

  // Interrupted a few steps before the stop (inside its window) and resumed: the same stop.
  const std::string resumed = testing::output_folder("collapse_rest_resumed");
  std::filesystem::remove_all(resumed);
  const long steps = rest["steps"].get<long>();
  options.directory = resumed;
  options.stop_after_steps = steps - 7;
  CHECK(testing::run_file(kExample, kRest, options)["status"] == "interrupted");
  options.stop_after_steps = 0;
  options.resume = resumed;
  const nlohmann::json again = testing::run_file(kExample, kRest, options);
  CHECK(again["status"] == "finished");
  CHECK(again["stop"] == "at rest");
  CHECK(again["steps"] == rest["steps"]);
  for (const char* key : {"stop_time", "runout", "final_height", "front", "max_displacement"}) {
    INFO(key);
    CHECK(again[key].get<double>() == rest[key].get<double>());
  }
  CHECK(contents(resumed + "/history.csv") == contents(resting + "/history.csv"));
  CHECK(contents(resumed + "/free_surface_profile.csv") ==
        contents(resting + "/free_surface_profile.csv"));
}

TEST_CASE("column-collapse scene: bad [analysis] keys exit 2 naming key, expected and found") {
  const std::string folder = testing::output_folder("collapse_rest_bad");
  struct Bad {
    const char* assignment;
    const char* key;
    const char* expected;
    const char* found;
  };
  const std::vector<Bad> cases = {
      {"analysis.rest_kinetic_energy_ratio=1.5", "rest_kinetic_energy_ratio", "expected", "1.5"},
      {"analysis.rest_kinetic_energy_ratio=0", "rest_kinetic_energy_ratio", "expected", "0"},
      {"analysis.rest_window=-0.1", "rest_window", "expected", "-0.1"},
      {"analysis.rest_deposit_change=0", "rest_deposit_change", "expected", "0"},
      {"analysis.stop_at_rest=\\\"yes\\\"", "stop_at_rest", "expected", "yes"},
      {"analysis.rest_windw=0.1", "rest_windw", "did you mean", "rest_window"},
      {"analysis.runout_thickness=0", "runout_thickness", "expected", "0"},
      {"analysis.runout_thickness=-0.02", "runout_thickness", "expected", "-0.02"},
      {"analysis.runout_thicknes=0.02", "runout_thicknes", "did you mean", "runout_thickness"}};
  for (const Bad& bad : cases) {
    INFO(bad.assignment);
    std::filesystem::remove_all(folder);
    const shearband_test::Run run = shearband_test::run(
        "sph " + kExample + " -o " + folder + " --set \"" + bad.assignment + "\"", true);
    INFO(run.output);
    CHECK(run.exit_code == 2);
    CHECK(run.output.find(bad.key) != std::string::npos);
    CHECK(run.output.find(bad.expected) != std::string::npos);
    CHECK(run.output.find(bad.found) != std::string::npos);
    CHECK_FALSE(std::filesystem::exists(folder + "/summary.json"));
  }
}

TEST_CASE("column-collapse scene: a thickness the deposit never reaches is written as null") {
  // 0.15 m is above the 0.1 m column: no column of the profile is that high, at any time.
  sph::RunOptions options;
  options.directory = testing::output_folder("collapse_thickness_null");
  std::filesystem::remove_all(options.directory);
  const nlohmann::json summary =
      testing::run_file(kExample,
                        {"sph.spacing=0.01", "loading.duration=0.01", "output.frames=0",
                         "output.plots=false", "analysis.runout_thickness=0.15"},
                        options);
  REQUIRE(summary["status"] == "finished");
  CHECK(summary["runout_thickness"].get<double>() == 0.15);
  CHECK(summary["front_at_thickness"].is_null());
  CHECK(summary["runout_at_thickness"].is_null());
  CHECK(summary["runout"].is_number());
}
