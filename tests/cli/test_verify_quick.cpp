// `shearband verify --quick` as issue #6 asks ctest to run it: the whole quick suite from the
// command line (about a minute of CPU here), exit 0 only when every return-mapping hard case
// meets its bound, and a report.md that embeds its figures and states the hard-case count.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "tests/run_executable.hpp"

using Catch::Matchers::Contains;

TEST_CASE("verify --quick writes its report and every return-mapping hard case passes",
          "[cli][verify]") {
  namespace fs = std::filesystem;
  const fs::path folder = fs::temp_directory_path() / "shearband-verify-quick";
  fs::remove_all(folder);
  const shearband_test::Run result =
      shearband_test::run("verify --quick -o " + folder.string(), false);
  INFO(result.output);
  CHECK(result.exit_code == 0);
  std::ifstream in(folder / "report.md");
  REQUIRE(in.good());
  std::stringstream report;
  report << in.rdbuf();
  CHECK_THAT(report.str(), Contains("hard cases (return-mapping): 20 of 20 pass"));
  CHECK_THAT(report.str(), Contains(".png)"));
  CHECK(fs::exists(folder / "hard_cases.csv"));
  CHECK(fs::exists(folder / "work_precision_orders.csv"));
  int figures = 0;
  for (const auto& entry : fs::directory_iterator(folder))
    figures += entry.path().extension() == ".png";
  CHECK(figures >= 20);
  fs::remove_all(folder);
}
