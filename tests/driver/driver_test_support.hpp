// Shared helpers of the driver tests: programs from TOML text, linear-elastic models, and the
// executable run as a user runs it.
#pragma once

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "config/config.hpp"
#include "driver/drive.hpp"
#include "driver/loading.hpp"
#include "models/linear_elastic.hpp"
#include "models/model_factory.hpp"
#include "tests/run_executable.hpp"

namespace shearband::testing {

inline TestProgram program_from(const std::string& toml) {
  Config config = Config::from_string(toml, "test.toml");
  return read_test_program(config);
}

// A model and its loading program from one TOML text ([material], [integration], [test] or
// [[stage]]), every key checked as `shearband drive` checks it.
struct DriveCase {
  std::unique_ptr<Model> model;
  TestProgram program;
};
inline DriveCase drive_case(const std::string& toml, const std::string& name = "test.toml") {
  Config config = Config::from_string(toml, name);
  ConfigSection material = config.section("material");
  ConfigSection integration = config.section_or_empty("integration");
  DriveCase result{make_model(material, integration), read_test_program(config)};
  config.reject_unknown();
  return result;
}

inline std::string temporary_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("shearband-driver-" + name)).string();
}

inline std::string write_temporary(const std::string& name, const std::string& text) {
  const std::string path = temporary_path(name);
  std::ofstream(path) << text;
  return path;
}

using shearband_test::Run;
inline Run run_executable(const std::string& arguments) {
  return shearband_test::run(arguments);
}

inline Vector6 tensor_components(const Vector6& mandel) {
  return components_from_mandel(mandel);
}

}  // namespace shearband::testing
