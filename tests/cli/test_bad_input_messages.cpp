// Issue 13, defects 11, 13 and 14, as the outside campaign reproduced them: each bad input exits
// 2 before any work, with a message that names the real problem (the file, key or option, what
// was expected and what was found), and leaves no output behind.
#include <sys/stat.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <string>

#include "tests/run_executable.hpp"

using Catch::Matchers::Contains;
using shearband_test::Run;
using shearband_test::run;

namespace {
std::string temporary(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("shearband-messages-" + name)).string();
}
std::string write_temporary(const std::string& name, const std::string& text) {
  const std::string path = temporary(name);
  std::ofstream(path, std::ios::binary) << text;
  return path;
}
const std::string kMohrCoulomb =
    "[material]\nmodel = \"mohr-coulomb\"\nE = 20.0e6\nnu = 0.3\ncohesion = 10.0e3\n"
    "friction_angle = 30.0\ndilation_angle = 0.0\n";
const std::string kBiaxialTest =
    "[test]\ntype = \"biaxial\"\nconfining_stress = 100.0e3\naxial_strain = 0.01\nsteps = 10\n";

bool has_control_byte(const std::string& text) {
  for (const unsigned char c : text) {
    if (c < 0x20 && c != '\n' && c != '\t') return true;
  }
  return false;
}
}  // namespace

TEST_CASE("a folder given as the configuration says so", "[cli][messages]") {
  const std::string folder = temporary("config-folder");
  std::filesystem::create_directories(folder);
  const Run result = run("drive " + folder);
  INFO(result.output);
  CHECK(result.exit_code == 2);
  CHECK_THAT(result.output, Contains(folder) && Contains("is a folder"));
  CHECK_THAT(result.output, !Contains("missing section"));
}

TEST_CASE("binary bytes in a configuration or a table are escaped, not printed raw",
          "[cli][messages]") {
  SECTION("configuration") {
    const std::string path = write_temporary("binary.toml", std::string("\x01\x02\x7f\xff=3\n", 7));
    const Run result = run("drive " + path);
    INFO(result.output);
    CHECK(result.exit_code == 2);
    CHECK_FALSE(has_control_byte(result.output));
  }
  SECTION("table cell") {
    const std::string table =
        write_temporary("binary-table.csv",
                        "time,eps_xx,eps_yy,eps_zz,eps_yz,eps_xz,eps_xy\n0,0,0,0,0,0,0\n"
                        "1,\x01\x02,0,0,0,0,0\n");
    const std::string config =
        write_temporary("binary-table.toml", kMohrCoulomb + "[test]\ntype = \"table\"\nfile = \"" +
                                                 table + "\"\nsteps_per_row = 2\n");
    const Run result = run("drive " + config);
    INFO(result.output);
    CHECK(result.exit_code == 2);
    CHECK_THAT(result.output,
               Contains("binary-table.csv:3") && Contains("eps_xx") && Contains("\\x01\\x02"));
    CHECK_FALSE(has_control_byte(result.output));
  }
}

TEST_CASE("a missing calibration data file names the key and the configuration",
          "[cli][messages]") {
  const std::string config = write_temporary(
      "calibration-missing.toml",
      "[material]\nmodel = \"mohr-coulomb-softening\"\nE = 20.0e6\nnu = 0.3\n"
      "cohesion = 10.0e3\nfriction_angle = 30.0\ndilation_angle = 0.0\n"
      "friction_angle_residual = 20.0\ncohesion_residual = 2.0e3\n"
      "softening_rate = 20.0\n"
      "[[parameter]]\nname = \"softening_rate\"\nlower = 1.0\nupper = 300.0\n"
      "[[experiment]]\ntype = \"triaxial-compression\"\nconfining_stress = 100.0e3\n"
      "file = \"no-such-measurements.csv\"\n");
  const Run result = run("calibrate " + config);
  INFO(result.output);
  CHECK(result.exit_code == 2);
  CHECK_THAT(result.output, Contains("calibration-missing.toml:") && Contains("file") &&
                                Contains("no-such-measurements.csv") && Contains("no file"));
}

// Defect 14: values so large that a run would be meaningless are refused with the range.
TEST_CASE("values far outside any soil are refused before work", "[cli][messages][ranges]") {
  const std::string output = temporary("ranges.csv");
  std::filesystem::remove(output);
  const auto refused = [&](const std::string& name, const std::string& text,
                           const std::string& key) {
    const std::string config = write_temporary(name, text);
    const Run result = run("drive " + config + " -o " + output);
    INFO(result.output);
    CHECK(result.exit_code == 2);
    CHECK_THAT(result.output, Contains(key) && Contains("10000000000"));
    CHECK_FALSE(std::filesystem::exists(output));
  };
  refused("huge-cohesion.toml",
          "[material]\nmodel = \"mohr-coulomb\"\nE = 20.0e6\nnu = 0.3\ncohesion = 1e300\n"
          "friction_angle = 30.0\ndilation_angle = 0.0\n" +
              kBiaxialTest,
          "material.cohesion");
  refused("huge-confining.toml",
          kMohrCoulomb +
              "[test]\ntype = \"biaxial\"\nconfining_stress = 1e300\naxial_strain = 0.01\n"
              "steps = 10\n",
          "test.confining_stress");
  {
    const std::string config = write_temporary(
        "huge-modulus.toml",
        "[material]\nmodel = \"linear-elastic\"\nE = 1e300\nnu = 0.3\n" + kBiaxialTest);
    const Run result = run("drive " + config);
    INFO(result.output);
    CHECK(result.exit_code == 2);
    CHECK_THAT(result.output, Contains("material.E") && Contains("1e+13"));
  }
  {
    const std::string config = write_temporary("step-range.toml", kMohrCoulomb);
    const Run result = run("step " + config + " --stress=1e300,0,0,0,0,0 --dstrain=0,0,0,0,0,0");
    INFO(result.output);
    CHECK(result.exit_code == 2);
    CHECK_THAT(result.output, Contains("--stress") && Contains("10000000000"));
  }
}

TEST_CASE("sph refuses confining_stress = 1e300 and an output under /proc before work",
          "[cli][messages][sph]") {
  const std::string folder = temporary("sph-range");
  std::filesystem::remove_all(folder);
  const std::string scene = std::string(SHEARBAND_SOURCE_DIR) + "/examples/sph/biaxial.toml";
  const Run huge = run("sph " + scene + " -o " + folder + " --set loading.confining_stress=1e300");
  INFO(huge.output);
  CHECK(huge.exit_code == 2);
  CHECK_THAT(huge.output, Contains("loading.confining_stress"));
  CHECK_FALSE(std::filesystem::exists(folder + "/summary.json"));
  const Run proc = run("sph " + scene + " -o /proc/shearband-output");
  INFO(proc.output);
  CHECK(proc.exit_code == 2);
  CHECK_THAT(proc.output, Contains("/proc"));
}

TEST_CASE("step --stress= with an empty value names --stress", "[cli][messages]") {
  const std::string config = write_temporary("step-empty.toml", kMohrCoulomb);
  const Run result = run("step " + config + " --stress= --dstrain=0,0,0,0,0,0");
  INFO(result.output);
  CHECK(result.exit_code == 2);
  CHECK_THAT(result.output, Contains("--stress"));
  CHECK_THAT(result.output, !Contains("--dstrain is required"));
}

TEST_CASE("an unknown section from --set is blamed on --set, not on the file", "[cli][messages]") {
  const std::string config = write_temporary("set-section.toml", kMohrCoulomb + kBiaxialTest);
  const Run result = run("drive " + config + " --set foo.bar=1");
  INFO(result.output);
  CHECK(result.exit_code == 2);
  CHECK_THAT(result.output, Contains("--set foo.bar") && Contains("unknown section [foo]"));
  CHECK_THAT(result.output, !Contains("set-section.toml"));
}

// A table file that is a FIFO made `drive` wait for a writer forever, and a folder gave "Header
// missing"; every data file a configuration names must now be a regular file, checked before
// work (config/ input_file).
TEST_CASE("a table file that is a FIFO or a folder is refused, not waited on", "[cli][messages]") {
  const std::string fifo = temporary("table-fifo.csv");
  std::filesystem::remove(fifo);
  REQUIRE(mkfifo(fifo.c_str(), 0600) == 0);
  const std::string folder = temporary("table-folder.csv");
  std::filesystem::create_directories(folder);
  for (const auto& [path, found] : {std::pair{fifo, "a FIFO"}, std::pair{folder, "a folder"}}) {
    const std::string config = write_temporary(
        "table-special.toml", kMohrCoulomb + "[test]\ntype = \"table\"\nfile = \"" + path +
                                  "\"\nconfining_stress = 100.0e3\nsteps_per_row = 5\n");
    const Run result = run("drive " + config + " -o " + temporary("table-special.csv"));
    INFO(result.output);
    CHECK(result.exit_code == 2);
    CHECK_THAT(result.output, Contains("table-special.toml:") && Contains("test.file") &&
                                  Contains(found) && Contains(path));
  }
  std::filesystem::remove(fifo);
}
