// The general scene (sph/scenes/general_scene.hpp) at coarse resolution: a two-layer column
// under gravity against the layered closed form sigma_v(y) = -sum rho_i g t_i, the slope preset
// and the general description of its polygon giving the same history, the column-collapse
// preset and its general description the same deposit, mass conservation against the polygon
// areas, a CSV soil, snapshots, a stopped run with two materials resumed bit for bit, and the
// catalogue of bad input refused before any work.
#include <algorithm>
#include <array>
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>

#include "../run_executable.hpp"
#include "core/constants.hpp"
#include "core/errors.hpp"
#include "scene_test_support.hpp"
#include "sph/engine.hpp"
#include "sph/geometry/presets.hpp"

using namespace shearband;
using namespace shearband::testing;

namespace {
constexpr double kGravity = 9.81;

// Two layers 0.5 m thick in a laterally confined column 0.5 m wide (fixed base, rollers on the
// sides): lower rho = 2000 kg/m3, E = 20 MPa; upper rho = 1600 kg/m3, E = 10 MPa (named
// material); nu = 0.3 in both, so K0 = nu / (1 - nu) = 3/7 in both.
const std::string kTwoLayers = R"(
[scene]
type = "general"
[[region]]
name = "lower"
polygon = [[0, 0], [0.5, 0], [0.5, 0.5], [0, 0.5], [0, 0]]
[region.material]
model = "linear-elastic"
E = 20.0e6
nu = 0.3
density = 2000.0
[[region]]
name = "upper"
polygon = [[0, 0.5], [0.5, 0.5], [0.5, 1.0], [0, 1.0], [0, 0.5]]
material = "fill"
[materials.fill]
model = "linear-elastic"
E = 10.0e6
nu = 0.3
density = 1600.0
[[wall]]
name = "base"
points = [[0, 0], [0.5, 0]]
type = "no-slip"
[[wall]]
name = "right"
points = [[0.5, 0], [0.5, 1.5]]
type = "free-slip"
[[wall]]
name = "left"
points = [[0, 0], [0, 1.5]]
type = "free-slip"
[sph]
spacing = 0.05
courant = 0.2
gravity = true
[initial_stress]
type = "k0"
[analysis]
mode = "collapse"
settle_duration = 1.0
duration = 0.002
[output]
frames = 0
plots = false
)";

// sigma_v at height y of the two-layer column (closed form, tension positive).
double layered_vertical_stress(double y) {
  const double upper = 1600.0 * std::min(0.5, 1.0 - y);
  const double lower = 2000.0 * std::max(0.0, 0.5 - y);
  return -kGravity * (upper + lower);
}

struct RowErrors {
  // Largest relative error of the two-row means (rows 2k and 2k + 1: the wavelength of the
  // odd-even stress mode, docs/slopes.md "Geostatic start") deeper than `skip`.
  double vertical = 0.0, lateral = 0.0;
  std::vector<std::array<double, 3>> rows;  // y0, sigma_yy and sigma_xx relative errors
};

// Row means of the settled stress against the closed form at each row's initial height (the
// mass above a particle does not change as the column compresses), and their two-row means
// against the closed form's, sigma_xx = K0 sigma_v.
RowErrors compare_rows(const sph::Particles<2>& particles, const std::vector<double>& initial_y,
                       double dx, double skip) {
  std::map<long, Vector6> sums;
  std::map<long, int> counts;
  for (std::size_t i = 0; i < particles.soil_count; ++i) {
    const long row = std::lround(initial_y[i] / dx - 0.5);
    sums.emplace(row, Vector6::Zero()).first->second +=
        components_from_mandel(particles.state[i].stress);
    ++counts[row];
  }
  RowErrors errors;
  const double k0 = 0.3 / 0.7;
  std::map<long, std::array<double, 3>> pairs;  // sigma_yy, sigma_xx, expected sigma_v sums
  for (const auto& [row, sum] : sums) {
    const double y0 = (row + 0.5) * dx;
    const Vector6 mean = sum / counts[row];
    const double expected = layered_vertical_stress(y0);
    errors.rows.push_back({y0, mean(1) / expected - 1.0, mean(0) / (k0 * expected) - 1.0});
    auto& pair = pairs[row / 2];
    pair[0] += mean(1);
    pair[1] += mean(0);
    pair[2] += expected;
  }
  for (const auto& [index, pair] : pairs) {
    if (1.0 - (2 * index + 1.5) * dx < skip) continue;  // the upper row of the pair too shallow
    errors.vertical = std::max(errors.vertical, std::abs(pair[0] / pair[2] - 1.0));
    errors.lateral = std::max(errors.lateral, std::abs(pair[1] / (k0 * pair[2]) - 1.0));
  }
  return errors;
}

struct Settled {
  RowErrors errors;
  nlohmann::json summary;
};

Settled settle(const std::string& text, const std::string& name, double skip) {
  Config config = Config::from_string(text, name + ".toml");
  sph::RunOptions options;
  options.directory = output_folder(name);
  options.progress = false;
  std::filesystem::remove_all(options.directory);
  Settled settled;
  std::vector<double> initial_y;
  options.on_case_end = [&](int k, const sph::Engine<2>& engine) {
    const auto& particles = engine.particles();
    if (k != 0) return;
    // The initial heights from the displacements of the damped stage.
    for (std::size_t i = 0; i < particles.soil_count; ++i) {
      initial_y.push_back(particles.position[i].y() - particles.displacement[i].y());
    }
    settled.errors = compare_rows(particles, initial_y, 0.05, skip);
  };
  settled.summary = sph::run_scene(config, options);
  return settled;
}

std::string number(double value) {
  std::ostringstream text;
  text << std::setprecision(17) << value;
  return text.str();
}

// The expected message parts of a refused file: every part must be in the error.
void refused(const std::string& text, const std::vector<std::string>& parts) {
  Config config = Config::from_string(text, "bad.toml");
  sph::RunOptions options;
  options.directory = output_folder("general_refused");
  options.progress = false;
  std::filesystem::remove_all(options.directory);
  try {
    sph::run_scene(config, options);
    FAIL("the file was accepted");
  } catch (const InputError& error) {
    const std::string message = error.what();
    INFO(message);
    for (const std::string& part : parts) CHECK(message.find(part) != std::string::npos);
  }
  CHECK_FALSE(std::filesystem::exists(options.directory + "/history.csv"));
}
}  // namespace

TEST_CASE("general scene: a two-layer column holds the layered geostatic stress within 1 %") {
  // K0 start (sigma_v from the layered weight above each particle) under damped gravity for
  // 1 s. Single rows alternate by up to +-2.6 % about the closed form in the upper layer (the
  // odd-even stress mode of docs/slopes.md, which carries no force); over two rows, deeper than
  // 6 dx (0.3 m), sigma_yy is within 1 % of -sum rho_i g t_i (measured 0.61 %) and sigma_xx
  // within 1.5 % of K0 times it (measured 0.97 %, at the layer interface).
  const Settled settled = settle(kTwoLayers, "general_two_layers", 6.0 * 0.05);
  INFO("sigma_yy " << settled.errors.vertical << ", sigma_xx " << settled.errors.lateral);
  CHECK(settled.summary["status"] == "finished");
  CHECK(settled.errors.vertical < 0.01);
  CHECK(settled.errors.lateral < 0.015);
  CHECK(settled.summary["materials"] == 2);
}

TEST_CASE("general scene: mass is the layers' density times their lattice area, and kept") {
  const nlohmann::json summary = settle(kTwoLayers, "general_mass", 1.0).summary;
  // 10 x 10 cells of 0.05 m in each layer: the lattice fills each 0.5 m square exactly.
  const double expected = (2000.0 + 1600.0) * 0.5 * 0.5;
  CHECK(summary["initial_mass"].get<double>() == Approx(expected).epsilon(1e-12));
  CHECK(summary["final_mass"].get<double>() == summary["initial_mass"].get<double>());
}

TEST_CASE("general scene: the slope's polygon gives the slope preset's history") {
  const std::string example = std::string(SHEARBAND_SOURCE_DIR) + "/examples/sph/slope.toml";
  const std::vector<std::string> collapse = {
      "analysis.mode=collapse", "analysis.settle_duration=0.5", "analysis.duration=0.5",
      "output.frames=0", "output.plots=false"};
  sph::RunOptions options;
  options.directory = output_folder("general_slope_preset");
  std::filesystem::remove_all(options.directory);
  const nlohmann::json preset = run_file(example, collapse, options);
  // Griffiths & Lane example 1 as the slope preset builds it (geometry/presets.hpp).
  shearband::sph::geometry::SlopeGeometry g;
  g.slope_height = 10.0;
  g.slope_angle = 26.565;
  g.crest_length = 12.0;
  const std::string toe = number(g.face_toe_x());
  const std::string text = R"(
[scene]
type = "general"
[[region]]
name = "slope"
polygon = [[0, 0], [)" + toe +
                           R"(, 0], [12, 10], [0, 10], [0, 0]]
[region.material]
model = "mohr-coulomb"
E = 1.0e8
nu = 0.3
cohesion = 10.0e3
friction_angle = 20.0
dilation_angle = 0.0
density = 2039.0
[[wall]]
name = "base"
points = [[0, 0], [)" + number(g.total_length()) +
                           R"(, 0]]
type = "no-slip"
[[wall]]
name = "back"
points = [[0, 10], [0, 0]]
type = "free-slip"
[sph]
spacing = 1.0
courant = 0.2
gravity = true
artificial_viscosity = true
alpha = 0.1
beta = 0.1
kernel_correction = false
damping_coefficient = 0.1
[analysis]
mode = "collapse"
settle_duration = 0.5
duration = 0.5
[output]
frames = 0
plots = false
)";
  const nlohmann::json general = run(text, "general_slope");
  CHECK(general["status"] == "finished");
  CHECK(contents(output_folder("general_slope") + "/history.csv") ==
        contents(output_folder("general_slope_preset") + "/history.csv"));
  CHECK(general["runout"].get<double>() == preset["runout"].get<double>());
  CHECK(general["max_displacement"].get<double>() == preset["max_displacement"].get<double>());
}

namespace {
// The Bui et al. (2008) column of examples/sph/column-collapse.toml at 10 mm as a general
// description: the column behind a gate gone at t = 0 (no damped stage), floor with friction
// tan(phi), free-slip back and end walls; mirrored, the column stands at the right end of the
// tank (x in [0.4, 0.6], back wall x = 0.6) and is released towards -x.
std::string general_column(bool mirrored) {
  const auto x = [&](double value) { return number(mirrored ? 0.6 - value : value); };
  const std::string mu = number(std::tan(19.8 * kRadiansPerDegree));
  return R"(
[scene]
type = "general"
[[region]]
polygon = [[)" +
         x(0) + R"(, 0], [)" + x(0.2) + R"(, 0], [)" + x(0.2) + R"(, 0.1], [)" + x(0) +
         R"(, 0.1], [)" + x(0) + R"(, 0]]
[region.material]
model = "mohr-coulomb"
E = 0.84e6
nu = 0.3
cohesion = 0.0
friction_angle = 19.8
dilation_angle = 0.0
density = 2650.0
[[wall]]
name = "floor"
points = [[)" +
         x(0) + R"(, 0], [)" + x(0.6) + R"(, 0]]
type = "frictional"
friction = )" +
         mu + R"(
[[wall]]
name = "back"
points = [[)" +
         x(0) + R"(, 0.15], [)" + x(0) + R"(, 0]]
type = "free-slip"
[[wall]]
name = "end"
points = [[)" +
         x(0.6) + R"(, 0], [)" + x(0.6) + R"(, 0.15]]
type = "free-slip"
[[wall]]
name = "gate"
points = [[)" +
         x(0.2) + R"(, 0], [)" + x(0.2) + R"(, 0.1]]
type = "free-slip"
gate = true
[sph]
spacing = 0.01
courant = 0.2
gravity = true
artificial_viscosity = true
alpha = 0.1
beta = 0.1
kernel_correction = false
[analysis]
mode = "collapse"
settle_duration = 0
duration = 0.3
[output]
frames = 0
plots = false
)";
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> fields;
  std::stringstream row(line);
  for (std::string field; std::getline(row, field, ',');) fields.push_back(field);
  return fields;
}

// The named columns of a history.csv text, header included, as CSV text.
std::string picked_columns(const std::string& history, const std::vector<std::string>& names) {
  std::istringstream in(history);
  std::string line;
  std::getline(in, line);
  const std::vector<std::string> header = split(line);
  std::vector<std::size_t> picked;
  for (const std::string& name : names) {
    const auto found = std::find(header.begin(), header.end(), name);
    REQUIRE(found != header.end());
    picked.push_back(static_cast<std::size_t>(found - header.begin()));
  }
  std::string text;
  for (std::vector<std::string> fields = header; !fields.empty();) {
    for (std::size_t k = 0; k < picked.size(); ++k) text += (k ? "," : "") + fields[picked[k]];
    text += '\n';
    fields = std::getline(in, line) ? split(line) : std::vector<std::string>{};
  }
  return text;
}
}  // namespace

TEST_CASE("general scene: the column's description gives the column-collapse preset's run") {
  // The preset builds this description from its [geometry], [floor] and [loading] keys and runs
  // it through the same path: the same steps, deposit and, column for column, history.
  const std::string example =
      std::string(SHEARBAND_SOURCE_DIR) + "/examples/sph/column-collapse.toml";
  sph::RunOptions options;
  options.directory = output_folder("general_column_preset");
  std::filesystem::remove_all(options.directory);
  const nlohmann::json preset = run_file(
      example,
      {"sph.spacing=0.01", "loading.duration=0.3", "output.frames=0", "output.plots=false"},
      options);
  const nlohmann::json general = run(general_column(false), "general_column");
  CHECK(general["status"] == "finished");
  CHECK(general["steps"] == preset["steps"]);
  // runout_thickness: H0/5 of the column, and a fifth of the general region's height, 0.1 m.
  for (const char* key : {"runout", "front", "final_height", "height_at_wall", "max_displacement",
                          "final_mass", "energy_rise", "released_potential_energy",
                          "runout_thickness", "front_at_thickness", "runout_at_thickness"}) {
    INFO(key);
    CHECK(general[key].get<double>() == preset[key].get<double>());
  }
  CHECK(preset["runout_ratio"].get<double>() == preset["runout"].get<double>() / 0.2);
  const std::vector<std::string> columns = {"time",          "kinetic_energy", "potential_energy",
                                            "internal_work", "front",          "height"};
  const std::string preset_history = contents(options.directory + "/history.csv");
  CHECK(picked_columns(preset_history, columns) == preset_history);
  CHECK(picked_columns(contents(output_folder("general_column") + "/history.csv"), columns) ==
        preset_history);
  CHECK(contents(output_folder("general_column") + "/free_surface_profile.csv") ==
        contents(options.directory + "/free_surface_profile.csv"));
}

TEST_CASE("general scene: a column released towards -x runs out as far as its mirror image") {
  // The same column mirrored about x = 0.3: the front is measured in the direction the deposit
  // spreads (analysis/collapse_measures.hpp measure_spreading), so the run-out, heights and
  // profile are the +x column's.
  const nlohmann::json plus = run(general_column(false), "general_column_plus");
  const nlohmann::json minus = run(general_column(true), "general_column_minus");
  REQUIRE(plus["status"] == "finished");
  REQUIRE(minus["status"] == "finished");
  CHECK(plus["runout_direction"] == "+x");
  CHECK(minus["runout_direction"] == "-x");
  const double dx = 0.01;
  INFO("runout +x " << plus["runout"] << ", -x " << minus["runout"]);
  CHECK(plus["runout"].get<double>() > 0.25 * 0.2);
  CHECK(minus["steps"] == plus["steps"]);
  for (const char* key : {"runout", "front", "final_height", "height_at_wall", "max_displacement",
                          "front_at_thickness", "runout_at_thickness"}) {
    INFO(key);
    CHECK(minus[key].get<double>() == Approx(plus[key].get<double>()).margin(1e-9 * dx));
  }
}

TEST_CASE("general scene: a stopped two-material run resumes bit for bit") {
  std::string text = replaced(kTwoLayers, "settle_duration = 1.0", "settle_duration = 0.1");
  text = replaced(text, "duration = 0.002", "duration = 0.05");
  const nlohmann::json straight = run(text, "general_straight");
  const long steps = straight["steps"].get<long>();
  const std::string folder = output_folder("general_stopped");
  std::filesystem::remove_all(folder);
  Config config = Config::from_string(text, "general_stopped.toml");
  sph::RunOptions options;
  options.directory = folder;
  options.progress = false;
  options.stop_after_steps = 3 * steps / 4;  // inside the free stage
  CHECK(sph::run_scene(config, options)["status"] == "interrupted");
  Config again = Config::from_string(text, "general_stopped.toml");
  options.stop_after_steps = 0;
  options.resume = folder;
  CHECK(sph::run_scene(again, options)["status"] == "finished");
  CHECK(contents(folder + "/history.csv") ==
        contents(output_folder("general_straight") + "/history.csv"));
}

TEST_CASE("general scene: soil particles from a CSV file, with snapshots") {
  // The upper layer's 10 x 10 lattice written as x,y,region rows over the lower polygon's
  // region: the same particles as the two polygons, so the same mass.
  const std::string folder = output_folder("general_csv");
  std::filesystem::create_directories(folder);
  const std::string csv = folder + "/soil.csv";
  {
    std::ofstream out(csv);
    out << "x,y,region\n";
    for (int row = 0; row < 20; ++row)
      for (int column = 0; column < 10; ++column)
        out << (column + 0.5) * 0.05 << ',' << (row + 0.5) * 0.05 << ','
            << (row < 10 ? "lower" : "2") << '\n';
  }
  std::string text =
      replaced(kTwoLayers, "polygon = [[0, 0], [0.5, 0], [0.5, 0.5], [0, 0.5], [0, 0]]\n", "");
  text = replaced(text, "polygon = [[0, 0.5], [0.5, 0.5], [0.5, 1.0], [0, 1.0], [0, 0.5]]\n", "");
  text = replaced(text, "[sph]", "[particles]\nfile = \"" + csv + "\"\n[sph]");
  text = replaced(text, "settle_duration = 1.0", "settle_duration = 0.2");
  text = replaced(text, "duration = 0.002", "duration = 0.02");
  text = replaced(text, "plots = false", "plots = false\nsnapshots = [0.0, 0.01]");
  const nlohmann::json summary = run(text, "general_csv_run");
  CHECK(summary["status"] == "finished");
  CHECK(summary["initial_mass"].get<double>() == Approx((2000.0 + 1600.0) * 0.25).epsilon(1e-12));
  REQUIRE(summary["snapshots"].size() == 2);
  const std::string snapshot = contents(output_folder("general_csv_run") + "/snapshot_02.csv");
  CHECK(std::count(snapshot.begin(), snapshot.end(), '\n') == 201);  // header + 200 particles
}

TEST_CASE("general scene: bad input is refused before any work, naming file, line and key") {
  // A self-intersecting polygon (a bow tie).
  refused(replaced(kTwoLayers, "[[0, 0], [0.5, 0], [0.5, 0.5], [0, 0.5], [0, 0]]",
                   "[[0, 0], [0.5, 0.5], [0.5, 0], [0, 0.5], [0, 0]]"),
          {"bad.toml:6", "region[1].polygon", "expected a simple polygon", "crossing"});
  // An open ring.
  refused(replaced(kTwoLayers, "[[0, 0], [0.5, 0], [0.5, 0.5], [0, 0.5], [0, 0]]",
                   "[[0, 0], [0.5, 0], [0.5, 0.5], [0, 0.5]]"),
          {"bad.toml:6", "region[1].polygon", "closed ring", "not the first"});
  // Overlapping regions.
  refused(replaced(kTwoLayers, "[[0, 0.5], [0.5, 0.5], [0.5, 1.0], [0, 1.0], [0, 0.5]]",
                   "[[0, 0.4], [0.5, 0.4], [0.5, 1.0], [0, 1.0], [0, 0.4]]"),
          {"bad.toml:14", "region \"upper\"", "overlap", "\"lower\""});
  // A region without material, and a material name without its table.
  refused(replaced(kTwoLayers, "material = \"fill\"\n", ""),
          {"region[2].material", "missing", "[materials]"});
  refused(replaced(kTwoLayers, "material = \"fill\"", "material = \"fil\""),
          {"bad.toml:15", "region[2].material", "[materials.fil]"});
  // Walls: an unknown type, friction without the frictional type, frictional without it.
  refused(replaced(kTwoLayers, "type = \"no-slip\"", "type = \"rough\""),
          {"bad.toml:", "wall[1].type", "\"no-slip\" \"free-slip\" \"frictional\"", "\"rough\""});
  refused(replaced(kTwoLayers, "type = \"no-slip\"", "type = \"no-slip\"\nfriction = 0.4"),
          {"wall[1].friction", "frictional"});
  refused(replaced(kTwoLayers, "type = \"no-slip\"", "type = \"frictional\""),
          {"wall[1].friction", "missing"});
  // An unknown key inside a region's material table.
  refused(replaced(kTwoLayers, "E = 20.0e6", "E = 20.0e6\nYoung = 3"),
          {"bad.toml:", "region[1].material.Young", "unknown key"});
  // The thickness of the front at a thickness is a height: positive.
  refused(replaced(kTwoLayers, "duration = 0.002", "duration = 0.002\nrunout_thickness = -0.1"),
          {"bad.toml:", "runout_thickness", "expected", "-0.1"});
}

TEST_CASE("general scene: CSV rows are checked with their file and line") {
  const std::string folder = output_folder("general_bad_csv");
  std::filesystem::create_directories(folder);
  std::string text =
      replaced(kTwoLayers, "polygon = [[0, 0], [0.5, 0], [0.5, 0.5], [0, 0.5], [0, 0]]\n", "");
  text = replaced(text, "polygon = [[0, 0.5], [0.5, 0.5], [0.5, 1.0], [0, 1.0], [0, 0.5]]\n", "");
  const auto with_rows = [&](const std::string& name, const std::string& rows) {
    const std::string path = folder + "/" + name + ".csv";
    std::ofstream(path) << rows;
    return replaced(text, "[sph]", "[particles]\nfile = \"" + path + "\"\n[sph]");
  };
  refused(with_rows("header", "x,y\n0.025,0.025\n"), {"header.csv:1", "x,y,region"});
  refused(with_rows("fields", "x,y,region\n0.025,0.025,lower\n0.075,0.025\n"),
          {"fields.csv:3", "expected 3 fields", "found 2"});
  refused(with_rows("number", "x,y,region\n0.025,abc,lower\n"),
          {"number.csv:2", "column y", "expected a finite number", "\"abc\""});
  refused(with_rows("region", "x,y,region\n0.025,0.025,clay\n"),
          {"region.csv:2", "column region", "lower, upper", "\"clay\""});
  refused(with_rows("twice", "x,y,region\n0.025,0.025,1\n# a comment\n0.026,0.024,2\n"),
          {"twice.csv:4", "one particle per cell", "line 2"});
  refused(with_rows("empty", "x,y,region\n"), {"empty.csv", "found none"});
  // And with polygons as well: the CSV gives the soil, regions only their materials.
  refused(replaced(with_rows("both", "x,y,region\n0.025,0.025,1\n"), "name = \"lower\"",
                   "name = \"lower\"\npolygon = [[0, 0], [1, 0], [1, 1], [0, 0]]"),
          {"region[1].polygon", "[particles]"});
}

TEST_CASE("general scene: `shearband sph` exits 2 on a bad file before any output") {
  const std::string folder = output_folder("general_cli_bad");
  std::filesystem::remove_all(folder);
  std::filesystem::create_directories(folder);
  const std::string file = folder + "/bad.toml";
  std::ofstream(file) << replaced(kTwoLayers, "type = \"free-slip\"", "type = \"slippery\"");
  const shearband_test::Run run =
      shearband_test::run("sph " + file + " -o " + folder + "/out", true);
  CHECK(run.exit_code == 2);
  CHECK(run.output.find("bad.toml:") != std::string::npos);
  CHECK(run.output.find("\"slippery\"") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(folder + "/out/summary.json"));
}

TEST_CASE("general scene: where the from-zero gravity start misses the layered stress",
          "[.investigation]") {
  // docs/slopes.md "Geostatic start": the row errors of the two-layer column for the K0 start
  // and for gravity loaded from zero, with longer damping and with the corrected gradient off.
  struct Variant {
    const char* label;
    std::vector<std::pair<std::string, std::string>> changes;
  };
  const std::vector<Variant> variants = {
      {"k0, 1 s", {}},
      {"gravity, 1 s", {{"type = \"k0\"", "type = \"gravity\""}}},
      {"gravity, 3 s",
       {{"type = \"k0\"", "type = \"gravity\""},
        {"settle_duration = 1.0", "settle_duration = 3.0"}}},
      {"gravity, 1 s, no kernel correction",
       {{"type = \"k0\"", "type = \"gravity\""},
        {"gravity = true", "gravity = true\nkernel_correction = false"}}},
      {"gravity, 1 s, no artificial viscosity",
       {{"type = \"k0\"", "type = \"gravity\""},
        {"gravity = true", "gravity = true\nartificial_viscosity = false"}}},
  };
  for (const Variant& variant : variants) {
    std::string text = kTwoLayers;
    for (const auto& [from, to] : variant.changes) text = replaced(text, from, to);
    const Settled settled = settle(text, "general_investigation", 4.8 * 0.05);
    std::cout << variant.label << ": largest below 4.8 dx: ";
    double worst_v = 0.0, worst_h = 0.0;
    for (const auto& row : settled.errors.rows) {
      if (1.0 - row[0] < 4.8 * 0.05) continue;
      worst_v = std::max(worst_v, std::abs(row[1]));
      worst_h = std::max(worst_h, std::abs(row[2]));
    }
    std::cout << worst_v << " (yy), " << worst_h
              << " (xx); two-row means deeper than 4.8 dx: " << settled.errors.vertical << " (yy), "
              << settled.errors.lateral << " (xx)\n  rows y0: yy xx\n";
    for (const auto& row : settled.errors.rows) {
      std::cout << "  " << row[0] << ": " << row[1] << " " << row[2] << "\n";
    }
  }
}

TEST_CASE("general scene: strength reduction divides the strength of every region") {
  // The slope preset's Griffiths & Lane slope split at x = 6 m into two regions of one named
  // material: two table entries, each reduced by F, so the trials at F = 1 (stable) and 2
  // (failed) must give the preset's verdicts, and their control displacements within 1 % (the
  // layered K0 start differs from the preset's in the last bits only).
  const std::string example = std::string(SHEARBAND_SOURCE_DIR) + "/examples/sph/slope.toml";
  const std::vector<std::string> search = {"analysis.lower=1.0", "analysis.upper=2.0",
                                           "analysis.tolerance=1.5", "output.frames=0",
                                           "output.plots=false"};
  sph::RunOptions options;
  options.directory = output_folder("general_reduction_preset");
  std::filesystem::remove_all(options.directory);
  const nlohmann::json preset = run_file(example, search, options);
  shearband::sph::geometry::SlopeGeometry g;
  g.slope_height = 10.0;
  g.slope_angle = 26.565;
  g.crest_length = 12.0;
  const std::string toe = number(g.face_toe_x());
  const std::string text = R"(
[scene]
type = "general"
[[region]]
name = "back"
polygon = [[0, 0], [6, 0], [6, 10], [0, 10], [0, 0]]
material = "clay"
[[region]]
name = "front"
polygon = [[6, 0], [)" + toe +
                           R"(, 0], [12, 10], [6, 10], [6, 0]]
material = "clay"
[materials.clay]
model = "mohr-coulomb"
E = 1.0e8
nu = 0.3
cohesion = 10.0e3
friction_angle = 20.0
dilation_angle = 0.0
density = 2039.0
[[wall]]
points = [[0, 0], [)" + toe +
                           R"(, 0]]
type = "no-slip"
[[wall]]
points = [[0, 10], [0, 0]]
type = "free-slip"
[sph]
spacing = 1.0
courant = 0.2
gravity = true
artificial_viscosity = true
alpha = 0.1
beta = 0.1
kernel_correction = false
damping_coefficient = 0.1
[analysis]
mode = "strength-reduction"
lower = 1.0
upper = 2.0
tolerance = 1.5
trial_duration = 3.0
window = 1.0
[output]
frames = 0
plots = false
)";
  const nlohmann::json general = run(text, "general_reduction");
  REQUIRE(general["trials"].size() == 2);
  REQUIRE(preset["trials"].size() == 2);
  for (int k = 0; k < 2; ++k) {
    CHECK(general["trials"][k]["verdict"] == preset["trials"][k]["verdict"]);
    CHECK(general["trials"][k]["control_displacement"].get<double>() ==
          Approx(preset["trials"][k]["control_displacement"].get<double>()).epsilon(0.01));
  }
  CHECK(general["trials"][0]["verdict"] == "stable");
  CHECK(general["trials"][1]["verdict"] == "failed");
}
