// The tests' main. Their outputs go to a temporary folder of this build, not to the shared /tmp,
// so that two builds' test runs at once never write into each other's folders:
// std::filesystem::temp_directory_path reads TMPDIR, set here before any test runs (a child
// process, the shearband executable some tests start, inherits it). It is set here rather than
// through the tests' ENVIRONMENT property because catch_discover_tests passes a list-valued
// property on as separate arguments, which kept only the first variable.
#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>

int main(int argc, char* argv[]) {
  std::filesystem::create_directories(SHEARBAND_TEST_TEMPORARY_DIR);
  setenv("TMPDIR", SHEARBAND_TEST_TEMPORARY_DIR, 1);
  return Catch::Session().run(argc, argv);
}
