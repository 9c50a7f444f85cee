#include <cstdio>
#include <cstdlib>

#include "fuzz/fuzz_target.hpp"

namespace shearband::fuzz {

void finding(const char* target, const char* what) {
  std::fprintf(stderr, "fuzz %s: %s\n", target, what);
  std::abort();
}

}  // namespace shearband::fuzz
