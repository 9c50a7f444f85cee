// The entry point every fuzz target defines: libFuzzer's, so that the same file links either
// with clang's -fsanitize=fuzzer (scripts/fuzz.sh) or with replay_main.cpp (the short ctest
// run). A finding is anything that ends the process: an exception that escapes, an abort from a
// failed check, a sanitizer report.
#pragma once
#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace shearband::fuzz {

// Stops the process with the message when a property of the target does not hold.
[[noreturn]] void finding(const char* target, const char* what);

}  // namespace shearband::fuzz
