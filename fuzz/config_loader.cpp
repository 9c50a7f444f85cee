// Fuzz target: a scene-free configuration file as `drive` reads it (TOML text), through every
// reader that runs before work starts: the model and its integration scheme, the loading program
// (with a table's CSV file), the reference's keys, the unknown-key check and the initial state.
// Bad input must end in InputError (exit 2, with file, line or key); anything else that escapes,
// or a crash, is a finding.
#include <string>
#include <string_view>

#include "config/config.hpp"
#include "core/errors.hpp"
#include "driver/drive.hpp"
#include "driver/loading.hpp"
#include "fuzz/fuzz_target.hpp"
#include "models/model_factory.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace shearband;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    Config config = Config::from_string(text, "fuzz.toml");
    ConfigSection material = config.section("material");
    ConfigSection integration = config.section_or_empty("integration");
    const auto model = make_model(material, integration);
    const TestProgram program = read_test_program(config);
    ConfigSection reference = config.section_or_empty("reference");
    reference.number_or("rtol", 1e-10, Range::open(0.0, 1e-3));
    config.reject_unknown();
    require_stages(program, config);
    initial_state(*model, program);
  } catch (const InputError&) {
  }
  return 0;
}
