// The `slope` scene through `shearband sph` at a very coarse spacing (1 m, 220 particles) on
// Griffiths & Lane (1999) example 1 (examples/sph/slope.toml): the K0 start under gravity holds
// with the full strength, a collapse run stopped after its damped stage resumes to the same
// history, and a short strength-reduction search brackets the published factor of safety.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "../run_executable.hpp"
#include "config/config.hpp"
#include "scene_test_support.hpp"

using namespace shearband;

namespace {
const std::string kExample = std::string(SHEARBAND_SOURCE_DIR) + "/examples/sph/slope.toml";

std::string contents(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

nlohmann::json run_slope(const std::string& name, const std::vector<std::string>& assignments) {
  const std::string folder = testing::output_folder(name);
  std::filesystem::remove_all(folder);
  std::string arguments = "sph " + kExample + " -o " + folder + " --set output.frames=0";
  for (const std::string& assignment : assignments) arguments += " --set " + assignment;
  const shearband_test::Run run = shearband_test::run(arguments + " 2>/dev/null", false);
  REQUIRE(run.exit_code == 0);
  return nlohmann::json::parse(contents(folder + "/summary.json"));
}

const std::vector<std::string> kCollapse = {"analysis.mode=collapse", "analysis.settle_duration=1",
                                            "analysis.duration=1"};
}  // namespace

TEST_CASE("slope scene: the Griffiths & Lane slope stands at full strength and resumes") {
  const nlohmann::json summary = run_slope("slope_collapse", kCollapse);
  CHECK(summary["status"] == "finished");
  // The start is the K0 stress of level ground; re-balancing it under the slope moves the soil
  // elastically, by less than the whole 1D elastic settlement of the crest column under its own
  // weight, gamma H^2 / (2 M) with M = E (1 - nu) / ((1 + nu)(1 - 2 nu)): 7.4 mm.
  const double young = 1e8, poisson = 0.3, gamma = 2039.0 * 9.81, height = 10.0;
  const double constrained = young * (1 - poisson) / ((1 + poisson) * (1 - 2 * poisson));
  const double settlement = gamma * height * height / (2.0 * constrained);
  CHECK(summary["max_displacement"].get<double>() < settlement);
  CHECK(summary["control_displacement"].get<double>() < settlement);
  CHECK(std::abs(summary["runout"].get<double>()) < 0.5);  // under half a cell: nothing ran out
  // The front at a fifth of the slope's height, 2 m: on the 1:2 face from (12, 10) to (32, 0),
  // 2 m high at x = 28 m, to a cell; its run-out is from the same initial width as `runout`'s.
  CHECK(summary["runout_thickness"].get<double>() == Approx(2.0).epsilon(1e-12));
  CHECK(summary["front_at_thickness"].get<double>() == Approx(28.0).margin(1.0));
  CHECK(summary["front"].get<double>() - summary["runout"].get<double>() ==
        Approx(summary["front_at_thickness"].get<double>() -
               summary["runout_at_thickness"].get<double>())
            .margin(1e-9));

  // Stopped in the free stage (the damped stage's end state is the scene's checkpoint state)
  // and resumed: the same history.
  const long steps = summary["steps"].get<long>();
  std::vector<std::string> quiet = kCollapse;
  quiet.insert(quiet.end(), {"output.frames=0", "output.plots=false"});
  const std::string folder = testing::output_folder("slope_stopped");
  std::filesystem::remove_all(folder);
  sph::RunOptions options;
  options.directory = folder;
  options.stop_after_steps = 3 * steps / 4;
  CHECK(testing::run_file(kExample, quiet, options)["status"] == "interrupted");
  options.stop_after_steps = 0;
  options.resume = folder;
  const nlohmann::json finished = testing::run_file(kExample, quiet, options);
  CHECK(finished["status"] == "finished");
  CHECK(finished["max_displacement"].get<double>() == summary["max_displacement"].get<double>());
  CHECK(contents(folder + "/history.csv") ==
        contents(testing::output_folder("slope_collapse") + "/history.csv"));
}

TEST_CASE("slope scene: a coarse strength-reduction search brackets Griffiths & Lane's 1.38") {
  // Trials 1.0 and 2.0, then one bisection (tolerance 0.6): the bracket must hold the
  // Bishop-Morgenstern factor of safety 1.38 of Griffiths & Lane (1999) Table 2.
  const nlohmann::json summary =
      run_slope("slope_reduction", {"analysis.tolerance=0.6", "output.plots=false"});
  CHECK(summary["outcome"] == "converged");
  const auto bracket = summary["factor_of_safety_bracket"];
  CHECK(bracket[0].get<double>() < 1.38);
  CHECK(bracket[1].get<double>() > 1.38);
  CHECK(summary["trials"].size() == 3);
  CHECK(summary["trials"][0]["verdict"] == "stable");
  CHECK(summary["trials"][1]["verdict"] == "failed");
  CHECK(
      std::filesystem::exists(testing::output_folder("slope_reduction") + "/failure_surface.csv"));
}
