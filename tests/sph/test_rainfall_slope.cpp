// The `rainfall-slope` scene (thesis §6.4.3).
// - At coarse resolution (dx = 1 m, 272 soil particles, two hydraulic steps of 60 s): the
//   staggered scheme brings the K0 start to rest under the initial suction and keeps it there
//   without rain; with rain the open surface is held at the rain's suction, water comes in, the
//   suction below the surface falls, and the skeleton is relaxed again; a run stopped in either
//   case resumes to the same bytes.
// - The failure, on a slope small enough for a wetted layer several particles deep (2 m high,
//   dx = 0.2 m, 305 soil particles): it must come from the suction drop, judged by a criterion
//   that shares no code with the scene, the infinite-slope factor of safety of Lu & Godt (2008)
//   computed from the suction the run measured.
#include <algorithm>
#include <array>
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/errors.hpp"
#include "scene_test_support.hpp"

using namespace shearband;

namespace {
const std::string kExample =
    std::string(SHEARBAND_SOURCE_DIR) + "/examples/sph/rainfall-slope.toml";
const std::vector<std::string> kCoarse = {"loading.duration=120",
                                          "loading.runout_duration=0.2",
                                          "hydraulics.time_step=60",
                                          "hydraulics.relaxation_minimum_steps=200",
                                          "hydraulics.relaxation_maximum_steps=3000",
                                          "sph.damping_coefficient=0.3",
                                          "output.suction_times=[0.0, 60.0]",
                                          "output.frames=0",
                                          "output.plots=false"};

// The slope of the failure test (its header says what and why), with a short run-out; the
// criterion below reads the snapshots at its suction_times.
const std::string kFailureExample =
    std::string(SHEARBAND_SOURCE_DIR) + "/examples/sph/rainfall-slope-failure.toml";
const std::vector<std::string> kSmall = {"loading.runout_duration=0.05", "output.frames=0",
                                         "output.plots=false"};
const std::vector<double> kSnapshotTimes = {0.0,    300.0,  600.0,  900.0,  1200.0, 1300.0, 1400.0,
                                            1500.0, 1600.0, 1800.0, 2000.0, 2400.0, 3000.0};

nlohmann::json run_slope(const std::string& name, std::vector<std::string> overrides,
                         const std::vector<std::string>& base = kCoarse,
                         sph::RunOptions options = {}, const std::string& file = kExample) {
  options.directory = testing::output_folder(name);
  if (options.resume.empty() && options.stop_after_steps == 0) {
    std::filesystem::remove_all(options.directory);
  }
  std::vector<std::string> all = base;
  all.insert(all.end(), overrides.begin(), overrides.end());
  return testing::run_file(file, all, options);
}

// ---- the independent criterion (scene_test_support.hpp), with Table 6.3's soil ----
// (A', B', c_max as printed: within 0.1 % of phi', c' at these suctions.)
testing::UnsaturatedSlopeSoil table_6_3_soil() {
  testing::UnsaturatedSlopeSoil soil;
  soil.unit_weight = 2700.0 * 9.81;
  soil.friction = 20.0;
  soil.cohesion = 1.0e3;
  soil.a = 1.0e-4;
  soil.b = 7.0e-4;
  soil.c_max = 15.0e3;
  soil.alpha = 1.496e-5;
  soil.n = 1.2;
  soil.angle = 45.0;
  soil.porosity = 0.35;  // the water's weight, from the example's 100 kPa start
  soil.initial_suction = 1.0e5;
  return soil;
}

double degrees(double value) {
  return value * M_PI / 180.0;
}

// x, y, suction of every particle of a suction snapshot (suction_NN.csv).
std::vector<std::array<double, 3>> read_snapshot(const std::string& path) {
  std::ifstream in(path);
  REQUIRE(in);
  std::string line;
  std::getline(in, line);
  std::vector<std::array<double, 3>> rows;
  while (std::getline(in, line)) {
    std::array<double, 3> row{};
    std::stringstream cells(line);
    std::string cell;
    for (double& value : row) {
      std::getline(cells, cell, ',');
      value = std::stod(cell);
    }
    rows.push_back(row);
  }
  return rows;
}

// The suction at (x, y): the mean of the particles' with Wendland's C2 weight (1 - r/R)^4 (1 + 4
// r/R) over R = dx, which goes to zero at R so that a particle moving across R does not make the
// value jump (an inverse-distance mean with a hard cut-off moved a factor of safety by 1.5 % when
// the particles moved by 0.25 mm); the nearest particle's where none is within R. R = 1.5 dx
// smooths the wetting front more and raises the factors by about 3 %.
double suction_near(const std::vector<std::array<double, 3>>& particles, double x, double y,
                    double dx) {
  const double radius = dx;
  double weighted = 0.0, weights = 0.0, nearest = INFINITY, nearest_suction = 0.0;
  for (const auto& p : particles) {
    const double distance = std::hypot(p[0] - x, p[1] - y);
    if (distance < nearest) nearest = distance, nearest_suction = p[2];
    if (distance >= radius) continue;
    const double q = distance / radius;
    const double w = std::pow(1.0 - q, 4) * (1.0 + 4.0 * q);
    weighted += w * p[2];
    weights += w;
  }
  return weights > 0.0 ? weighted / weights : nearest_suction;
}

// The smallest factor over planes parallel to the face at the middle of the face, at normal
// depths d from 1.5 dx (below the row the rain holds) to a quarter of the face's length (planes
// long against their depth, where the infinite slope stands for the face); a plane at normal
// depth d is at vertical depth d / cos(beta). The suction at each depth is suction_near's at the
// point on the face's normal, and the soil above
// the plane weighs its mean unit weight over the normal from 0.25 dx (taken up to the face).
double smallest_factor(const std::vector<std::array<double, 3>>& particles,
                       const testing::UnsaturatedSlopeSoil& soil) {
  const double dx = 0.2, height = 2.0, crest = 2.0, foundation = 1.0;
  const double beta = degrees(soil.angle);
  const double face = height / std::sin(beta);
  const double x0 = crest + 0.5 * height / std::tan(beta), y0 = foundation + 0.5 * height;
  const double step = 0.25 * dx;
  auto suction_at = [&](double depth) {
    return suction_near(particles, x0 - depth * std::sin(beta), y0 - depth * std::cos(beta), dx);
  };
  double smallest = INFINITY;
  double previous = testing::unit_weight_at(soil, suction_at(step));
  double weight = previous * step;  // of the soil above, per unit area of the plane
  for (double depth = 2.0 * step; depth <= 0.25 * face + 1e-9; depth += step) {
    const double suction = suction_at(depth);
    const double unit_weight = testing::unit_weight_at(soil, suction);
    weight += 0.5 * (previous + unit_weight) * step;
    previous = unit_weight;
    if (depth < 1.5 * dx - 1e-9) continue;
    smallest = std::min(smallest, testing::infinite_slope_factor(soil, depth / std::cos(beta),
                                                                 suction, weight / depth));
  }
  return smallest;
}

// Bishop's simplified factor of the small slope (scene_test_support.hpp): the smallest over
// circles whose slip mass is at least 1.5 dx deep somewhere (a shallower one lies in the row the
// rain holds), the suction of a point suction_near's, tabulated on a 5 cm grid.
double smallest_circle_factor(const std::vector<std::array<double, 3>>& particles,
                              const testing::UnsaturatedSlopeSoil& soil) {
  const double dx = 0.2, height = 2.0, crest = 2.0, toe = 2.0, foundation = 1.0;
  const double run = height / std::tan(degrees(soil.angle)), length = crest + run + toe;
  const double cell = 0.05;
  const int columns = static_cast<int>(std::lround(length / cell)) + 1;
  const int rows = static_cast<int>(std::lround((foundation + height) / cell)) + 1;
  std::vector<double> table(static_cast<std::size_t>(columns) * rows);
  for (int i = 0; i < columns; ++i) {
    for (int j = 0; j < rows; ++j) {
      table[static_cast<std::size_t>(i) * rows + j] =
          suction_near(particles, i * cell, j * cell, dx);
    }
  }
  testing::SlopeSection section;
  section.x_max = length;
  section.surface = [=](double x) {
    return foundation + std::clamp(height - (x - crest) * height / run, 0.0, height);
  };
  section.suction = [&](double x, double y) {
    const int i = std::clamp(static_cast<int>(std::lround(x / cell)), 0, columns - 1);
    const int j = std::clamp(static_cast<int>(std::lround(y / cell)), 0, rows - 1);
    return table[static_cast<std::size_t>(i) * rows + j];
  };
  const testing::CircleGrid grid{crest, length + 0.8, foundation + 1.0, 8.0};
  return testing::smallest_bishop_factor(soil, section, grid, 1.5 * dx);
}

// The time and the factor of every suction snapshot a run of the small slope lists.
struct SnapshotFactor {
  double time, factor, infinite_slope;  // Bishop's simplified, the infinite slope's
};
std::vector<SnapshotFactor> factors_of(const std::string& folder, const nlohmann::json& summary) {
  std::vector<SnapshotFactor> factors;
  for (const auto& snapshot : summary["suction_snapshots"]) {
    const std::string file = folder + "/" + snapshot["file"].get<std::string>();
    const std::vector<std::array<double, 3>> particles = read_snapshot(file);
    factors.push_back({snapshot["time"].get<double>(),
                       smallest_circle_factor(particles, table_6_3_soil()),
                       smallest_factor(particles, table_6_3_soil())});
  }
  return factors;
}

// The history column `name` of the last row of case 0 (the rain).
double last_rain_value(const std::string& folder, const std::string& name) {
  return testing::history_column(folder, name, 0).back();
}
}  // namespace

TEST_CASE("rainfall-slope: the start stands under its suction, rain lowers it from the surface",
          "[sph][scene][unsaturated]") {
  const nlohmann::json dry = run_slope("rainfall_control", {"loading.rain=false"});
  const nlohmann::json wet = run_slope("rainfall", {});
  INFO("with rain: " << wet.dump());
  INFO("without rain: " << dry.dump());
  REQUIRE(dry["status"] == "finished");
  REQUIRE(wet["status"] == "finished");
  // Without rain the start's relaxation settles, no suction moves by the relaxation threshold,
  // and the slope moves by its elastic settlement only: the weight of the 12 m crest over E,
  // rho g H^2 / E = 0.019 m, and a suction shrinkage S_r s H / E of the same order.
  CHECK_FALSE(dry["failed"].get<bool>());
  CHECK(dry["relaxations"].get<long>() == 1);
  CHECK(dry["max_displacement"].get<double>() < 0.05);
  CHECK(last_rain_value(testing::output_folder("rainfall_control"), "boundary_inflow") == 0.0);
  // With rain: the surface held at 1 kPa, water entering, the suction just below it falling far
  // enough to call another relaxation.
  const std::string folder = testing::output_folder("rainfall");
  CHECK(last_rain_value(folder, "surface_suction") == Approx(1.0e3));
  CHECK(last_rain_value(folder, "boundary_inflow") > 0.0);
  CHECK(wet["relaxations"].get<long>() >= 2);
}

TEST_CASE(
    "rainfall-slope: refuses a slope without gravity, snapshots after the rain, water heavier than "
    "the soil, a volume handover without the fixed-stress storage",
    "[sph][scene][unsaturated]") {
  sph::RunOptions options;
  options.directory = testing::output_folder("rainfall_bad");
  CHECK_THROWS_WITH(testing::run_file(kExample, {"sph.gravity=false"}, options),
                    Catch::Contains("gravity"));
  CHECK_THROWS_WITH(testing::run_file(kExample, {"output.suction_times=[0.0, 7200.0]"}, options),
                    Catch::Contains("suction_times"));
  CHECK_THROWS_WITH(testing::run_file(kExample, {"loading.rain_suction=-1.0"}, options),
                    Catch::Contains("rain_suction"));
  // With the water's weight the file's density is the mixture's at the start, so it must be
  // above n S_r rho_l (0.35 x 0.60 x 1000 = 210 kg/m3 at 800 kPa on Table 6.3's curve).
  CHECK_THROWS_WITH(testing::run_file(kExample, {"material.density=150.0"}, options),
                    Catch::Contains("water_weight"));
  // The handover without the fixed-stress storage is the drained split (docs/sph.md).
  CHECK_THROWS_WITH(
      testing::run_file(
          kExample, {"hydraulics.fixed_stress_storage=false", "hydraulics.porosity_update=true"},
          options),
      Catch::Contains("porosity_update") && Catch::Contains("fixed_stress_storage"));
  CHECK_THROWS_WITH(testing::run_file(kExample, {"hydraulics.porosity_update=\"maybe\""}, options),
                    Catch::Contains("porosity_update"));
  CHECK_NOTHROW(
      testing::run_file(kExample,
                        {"material.density=150.0", "hydraulics.water_weight=false",
                         "loading.duration=1.0", "loading.runout_duration=0.001",
                         "output.suction_times=[0.0]", "output.frames=0", "output.plots=false"},
                        options));
}

TEST_CASE("rainfall-slope: a stopped run resumes to the same history and frames",
          "[sph][scene][unsaturated]") {
  const std::string straight = testing::output_folder("rainfall_straight");
  const nlohmann::json first = run_slope("rainfall_straight", {"output.frames=2"});
  REQUIRE(first["status"] == "finished");
  const long steps = first["steps"].get<long>();
  // Once in the rain (after its first hydraulic step, in the middle of the staggered scheme),
  // once in the run-out (whose start was carried over from the rain case).
  for (long stop : {1L, steps / 2 + 7}) {
    INFO("stopped after " << stop << " of " << steps << " steps");
    const std::string name = "rainfall_stopped_" + std::to_string(stop);
    const std::string stopped = testing::output_folder(name);
    std::filesystem::remove_all(stopped);
    sph::RunOptions options;
    options.stop_after_steps = stop;
    CHECK(run_slope(name, {"output.frames=2"}, kCoarse, options)["status"] == "interrupted");
    options.stop_after_steps = 0;
    options.resume = stopped;
    const nlohmann::json resumed = run_slope(name, {"output.frames=2"}, kCoarse, options);
    CHECK(resumed["status"] == "finished");
    CHECK(testing::contents(stopped + "/history.csv") ==
          testing::contents(straight + "/history.csv"));
    CHECK(testing::contents(stopped + "/final_state.csv") ==
          testing::contents(straight + "/final_state.csv"));
    CHECK(testing::contents(stopped + "/suction_02.csv") ==
          testing::contents(straight + "/suction_02.csv"));
    for (const char* frame : {"/frames/frame_0000.vtp", "/frames/frame_0001.vtp"}) {
      CHECK(testing::contents(stopped + frame) == testing::contents(straight + frame));
    }
    CHECK(resumed["max_displacement"] == first["max_displacement"]);
  }
}

TEST_CASE("rainfall-slope: the face fails when the rain has taken its suction, not before",
          "[sph][scene][unsaturated][slow]") {
  const nlohmann::json dry =
      run_slope("rainfall_small_control", {"loading.rain=false"}, kSmall, {}, kFailureExample);
  const nlohmann::json wet = run_slope("rainfall_small", {}, kSmall, {}, kFailureExample);
  INFO("with rain: " << wet.dump());
  INFO("without rain: " << dry.dump());
  REQUIRE(dry["status"] == "finished");
  REQUIRE(wet["status"] == "finished");
  const std::vector<SnapshotFactor> control =
      factors_of(testing::output_folder("rainfall_small_control"), dry);
  const std::vector<SnapshotFactor> rain =
      factors_of(testing::output_folder("rainfall_small"), wet);
  const double failure = wet["failed"].get<bool>() ? wet["failure_time"].get<double>() : -1.0;
  {  // the criterion beside the run, for scripts/rainfall-slope-failure.sh's figure: the rain's
     // snapshots stop at the failure (its own time), the control's run on (NaN: not taken)
    std::ofstream out(testing::output_folder("rainfall_small") + "/factor_of_safety.csv");
    out << "time,rain,control,failure_time,rain_infinite_slope,control_infinite_slope\n";
    const std::size_t rained = failure < 0.0 ? rain.size() : rain.size() - 1;
    for (std::size_t k = 0; k <= control.size(); ++k) {
      if (k == rained && failure >= 0.0) {  // the failure's own, in time order
        out << failure << ',' << rain.back().factor << ",NaN," << failure << ','
            << rain.back().infinite_slope << ",NaN\n";
      }
      if (k == control.size()) break;
      out << kSnapshotTimes[k] << ',' << (k < rained ? rain[k].factor : NAN) << ','
          << control[k].factor << ',' << failure << ','
          << (k < rained ? rain[k].infinite_slope : NAN) << ',' << control[k].infinite_slope
          << '\n';
    }
  }
  // Without rain the suction holds and so does the slope: no failure, nothing moves beyond the
  // elastic settlement (of the order of rho g H^2 / E over the 3 m from the base to the crest),
  // the criterion far above 1 all the time, at every requested time.
  CHECK_FALSE(dry["failed"].get<bool>());
  CHECK(dry["max_displacement"].get<double>() < 3.0 * 2700.0 * 9.81 * 3.0 * 3.0 / 200.0e6);
  CHECK(control.size() == kSnapshotTimes.size());
  for (const SnapshotFactor& snapshot : control) CHECK(snapshot.factor > 2.0);
  // With rain: the slope fails inside the rain, when limit equilibrium of the suction it has
  // then puts the face at its limit, within 5 % (the SPH strength of a dry slope is within 5 % of
  // limit equilibrium, docs/slopes.md; measured 1.011). Not before, so the slope did not fail
  // while the criterion still gave it a margin: every earlier snapshot's factor is above the
  // failure's. The rain's snapshots are the requested times before the failure and the
  // failure's own, the last.
  REQUIRE(wet["failed"].get<bool>());
  REQUIRE(rain.size() >= 2);
  const std::size_t after = rain.size() - 1;  // the state at failure
  CHECK(rain[after].time == failure);
  CHECK(rain[after - 1].time <= failure);
  std::vector<double> factors, infinite_slope;
  for (const SnapshotFactor& snapshot : rain) {
    factors.push_back(snapshot.factor);
    infinite_slope.push_back(snapshot.infinite_slope);
  }
  CAPTURE(failure, factors, infinite_slope);
  CHECK(rain[0].factor > 2.0);
  CHECK(rain[after].factor == Approx(1.0).margin(0.05));
  for (std::size_t k = 0; k < after; ++k) {
    if (rain[k].time < failure) CHECK(rain[k].factor > rain[after].factor);
  }
  // The infinite slope, which leaves out the resistance of the slip's ends, is below 1 by then.
  CHECK(rain[after].infinite_slope < 1.0);
  // The slip zone is the wetted zone: its suction at failure is a small part of the start's.
  CHECK(wet["slip_zone_suction_at_failure"].get<double>() < 0.1 * 100.0e3);
}
