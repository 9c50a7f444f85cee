// Fuzz target: the CSV table of `[test] type = "table"` (driver/loading.cpp), written to a file
// of this process and read as `drive` reads it. Bad rows must end in InputError naming the file
// and line; anything else that escapes, or a crash, is a finding.
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "config/config.hpp"
#include "core/errors.hpp"
#include "driver/loading.hpp"
#include "fuzz/fuzz_target.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace shearband;
  static const std::string path = "fuzz-table-" + std::to_string(getpid()) + ".csv";
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), std::streamsize(size));
  }
  const std::string text =
      "[material]\nmodel = \"linear-elastic\"\nE = 20.0e6\nnu = 0.3\n"
      "[test]\ntype = \"table\"\nfile = \"" +
      path + "\"\nsteps_per_row = 2\n";
  try {
    Config config = Config::from_string(text, "fuzz.toml");
    const TestProgram program = read_test_program(config);
    for (const Stage& stage : program.stages) {
      if (!(stage.steps >= 1)) shearband::fuzz::finding("table_loader", "a stage without steps");
      if (!(stage.duration > 0.0) || !stage.table_end.allFinite() || !(stage.suction >= 0.0)) {
        shearband::fuzz::finding("table_loader",
                                 "a row accepted with a non-finite value, a "
                                 "negative suction or time that does not advance");
      }
    }
  } catch (const InputError&) {
  }
  std::remove(path.c_str());
  return 0;
}
