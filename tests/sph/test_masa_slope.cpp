// The `masa-slope` scene (thesis §6.4.4, Table 6.4), at dx = 0.2 m (5 particles across the 1 m
// layer, 195 soil particles):
// - the K0 start settles on its 2.5 kPa of suction; the drained floor under the toe takes no
//   water from the unsaturated soil (a held pressure there would feed it: terms/seepage.hpp);
//   with rain the face holds the rain's 0.75 kPa, water comes in, and what the soil holds grows
//   by the water counted through the boundaries, to round-off;
// - the layer fails only once the suction at its base has gone, judged by a criterion that shares
//   no code with the scene: the infinite-slope factor of safety of Lu & Godt (2008) at the frame
//   (scene_test_support.hpp) from the bottom section's suction the run measured;
// - bad input is refused with the key.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "scene_test_support.hpp"

using namespace shearband;

namespace {
const std::string kExample = std::string(SHEARBAND_SOURCE_DIR) + "/examples/sph/masa-slope.toml";
const std::vector<std::string> kCoarse = {"sph.spacing=0.2",
                                          "loading.duration=120",
                                          "loading.runout_duration=0.1",
                                          "hydraulics.time_step=60",
                                          "hydraulics.relaxation_minimum_steps=200",
                                          "hydraulics.relaxation_maximum_steps=20000",
                                          "output.suction_times=[0.0, 60.0, 120.0]",
                                          "output.frames=0",
                                          "output.plots=false"};

// Table 6.4 (alpha in 1/Pa, A' in degrees per atmosphere: docs/validation.md), the frame's 40 deg.
testing::UnsaturatedSlopeSoil table_6_4_soil() {
  testing::UnsaturatedSlopeSoil soil;
  soil.unit_weight = 1773.0 * 9.81;
  soil.friction = 30.0;
  soil.cohesion = 10.0;
  soil.a = 200.0;
  soil.b = 20.0;
  soil.c_max = 5.0e3;
  soil.alpha = 1.5e-3;
  soil.n = 1.6;
  soil.saturation_max = 0.9;
  soil.angle = 40.0;
  soil.porosity = 0.382;  // the water's weight, from the example's 2.5 kPa start
  soil.initial_suction = 2.5e3;
  return soil;
}
// The plane along the frame: the layer's 1 m normal to it, in vertical depth.
const double kBaseDepth = 1.0 / std::cos(40.0 * M_PI / 180.0);

nlohmann::json run_masa(const std::string& name, std::vector<std::string> overrides,
                        const std::vector<std::string>& base = kCoarse) {
  sph::RunOptions options;
  options.directory = testing::output_folder(name);
  std::filesystem::remove_all(options.directory);
  std::vector<std::string> all = base;
  all.insert(all.end(), overrides.begin(), overrides.end());
  return testing::run_file(kExample, all, options);
}

// The rows of case 0 (the rain) of history.csv, column `name`.
std::vector<double> rain_column(const std::string& folder, const std::string& name) {
  return testing::history_column(folder, name, 0);
}
}  // namespace

TEST_CASE("masa-slope: the start stands on its suction, rain brings water in, the balance closes",
          "[sph][scene][unsaturated]") {
  const nlohmann::json dry = run_masa("masa_control", {"loading.rain=false"});
  const nlohmann::json wet = run_masa("masa_rain", {});
  INFO("with rain: " << wet.dump());
  INFO("without rain: " << dry.dump());
  REQUIRE(dry["status"] == "finished");
  REQUIRE(wet["status"] == "finished");
  CHECK(dry["scene"] == "masa-slope");
  CHECK(dry["floor_condition"] == "drained");
  // The base's factor at the start is above 1 (1.07): the K0 start settles, and within 120 s
  // neither run fails; the displacement is the K0 start's adjustment on the 40 deg frame (a few
  // cm: the layer's weight over E, gamma t^2 / E, is 3.5 mm; the rest is plastic creep at the
  // frame, where the factor is near 1).
  CHECK(testing::infinite_slope_factor(table_6_4_soil(), kBaseDepth, 2.5e3) > 1.05);
  CHECK_FALSE(dry["failed"].get<bool>());
  CHECK_FALSE(wet["failed"].get<bool>());
  CHECK(dry["max_displacement"].get<double>() < 0.05);
  // No water through the drain: the soil at it is unsaturated.
  const std::string control = testing::output_folder("masa_control");
  CHECK(rain_column(control, "boundary_inflow").back() == 0.0);
  const std::vector<double> still = rain_column(control, "water_volume");
  CHECK(still.back() == Approx(still.front()).epsilon(1e-12));
  // With rain: the face at the rain's suction, water in, the balance closed to round-off.
  const std::string folder = testing::output_folder("masa_rain");
  CHECK(rain_column(folder, "surface_suction").back() == Approx(750.0));
  const std::vector<double> water = rain_column(folder, "water_volume");
  const double inflow = rain_column(folder, "boundary_inflow").back();
  CHECK(inflow > 0.0);
  CHECK(water.back() - water.front() == Approx(inflow).epsilon(1e-9));
  CHECK(wet["relaxations"].get<long>() >= 2);
}

TEST_CASE("masa-slope: the layer fails once the suction at its base has gone, not before",
          "[sph][scene][unsaturated]") {
  // 600 s of rain. The uniform start is no hydraulic equilibrium: water drains to the
  // impermeable frame (Eq 6.56's permeability is 0.11 kappa_s at 2.5 kPa), the base wets from
  // below as the face does from the rain, and the layer slips at the frame (docs/validation.md).
  const nlohmann::json wet =
      run_masa("masa_failure", {"loading.duration=600", "loading.runout_duration=1.0",
                                "output.suction_times=[0.0, 300.0, 600.0]"});
  INFO(wet.dump());
  REQUIRE(wet["status"] == "finished");
  REQUIRE(wet["failed"].get<bool>());
  const double failure = wet["failure_time"].get<double>();
  CHECK(failure > 0.0);  // not the start's relaxation
  // The factor at the frame from the bottom section's mean suction (the frame's own row is
  // wetter still, water gathering on it): above 1 at every row before the failure was noticed
  // but the last, below 1 at the failure.
  const std::string folder = testing::output_folder("masa_failure");
  const std::vector<double> times = rain_column(folder, "time");
  const std::vector<double> deep = rain_column(folder, "deep_suction");
  const testing::UnsaturatedSlopeSoil soil = table_6_4_soil();
  const double at_failure = testing::infinite_slope_factor(
      soil, kBaseDepth, wet["deep_suction_at_failure"].get<double>());
  CAPTURE(failure, at_failure, deep);
  CHECK(at_failure < 1.0);
  for (std::size_t k = 0; k < times.size() && times[k] + 60.0 < failure; ++k) {
    CHECK(testing::infinite_slope_factor(soil, kBaseDepth, deep[k]) > 1.0);
  }
  // It moved: the slip of the run-out is many times the creep of the start.
  CHECK(wet["max_displacement"].get<double>() > 0.1);
}

TEST_CASE("masa-slope: refuses bad geometry and hydraulic conditions",
          "[sph][scene][unsaturated]") {
  sph::RunOptions options;
  options.directory = testing::output_folder("masa_bad");
  const auto refuses = [&](const std::string& assignment, const std::string& key) {
    std::vector<std::string> all = kCoarse;
    all.push_back(assignment);
    CHECK_THROWS_WITH(testing::run_file(kExample, all, options), Catch::Contains(key));
  };
  refuses("hydraulics.floor_condition=\"open\"", "floor_condition");
  refuses("hydraulics.frame_condition=\"prescribed\"", "frame_condition");
  refuses("geometry.frame_angle=95.0", "frame_angle");
  refuses("geometry.thickness=0.5", "thickness");  // under two kernel supports at dx = 0.2
  refuses("geometry.thickness=4.0", "thickness");  // wider at the crest than the frame's run
  refuses("geometry.floor_length=-1.0", "floor_length");
  refuses("sph.gravity=false", "gravity");
}
