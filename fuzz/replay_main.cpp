// The fuzz targets without libFuzzer: every file given and every file of the folders given, then
// `--inputs N` inputs made from them by a fixed-seed mutator (bit flips, byte changes, insertions,
// deletions, truncations, splices of two files, runs of interesting bytes). Deterministic, so a
// ctest run that fails fails again; the input that failed is written to `fuzz-finding.bin` in the
// working folder before it runs. The long, coverage-guided search is scripts/fuzz.sh.
//   fuzz_NAME [--inputs N] [--seed S] FILE_OR_FOLDER...   (--inputs 0 replays the files only)
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include "fuzz/fuzz_target.hpp"

namespace {

using Bytes = std::vector<std::uint8_t>;

Bytes read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return Bytes(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

Bytes mutate(const std::vector<Bytes>& corpus, std::mt19937_64& random) {
  Bytes input = corpus[random() % corpus.size()];
  static const std::uint8_t interesting[] = {0,   1,    0x7f, 0x80, 0xff, '"', '\'', '[', ']', '=',
                                             ',', '\n', '\r', '#',  '-',  'e', '.',  '0', '9', ' '};
  const int edits = 1 + static_cast<int>(random() % 8);
  for (int edit = 0; edit < edits; ++edit) {
    const std::size_t at = input.empty() ? 0 : random() % (input.size() + 1);
    switch (random() % 7) {
      case 0:
        if (at < input.size()) input[at] ^= std::uint8_t(1u << (random() % 8));
        break;
      case 1:
        if (at < input.size()) input[at] = std::uint8_t(random());
        break;
      case 2:
        input.insert(input.begin() + at, interesting[random() % sizeof interesting]);
        break;
      case 3:
        if (at < input.size()) input.erase(input.begin() + at);
        break;
      case 4:
        input.resize(at);
        break;
      case 5: {
        const Bytes& other = corpus[random() % corpus.size()];
        if (other.empty()) break;
        const std::size_t from = random() % other.size();
        const std::size_t length = std::min<std::size_t>(other.size() - from, random() % 64);
        input.insert(input.begin() + at, other.begin() + from, other.begin() + from + length);
        break;
      }
      default: {
        const std::uint8_t byte = interesting[random() % sizeof interesting];
        input.insert(input.begin() + at, 1 + random() % 16, byte);
      }
    }
  }
  return input;
}

void run(const Bytes& input) {
  {
    std::ofstream out("fuzz-finding.bin", std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(input.data()), std::streamsize(input.size()));
  }
  LLVMFuzzerTestOneInput(input.data(), input.size());
}

}  // namespace

int main(int argc, char** argv) {
  long inputs = 1000;
  unsigned long long seed = 1;
  std::vector<Bytes> corpus;
  for (int i = 1; i < argc; ++i) {
    const std::string argument = argv[i];
    if (argument == "--inputs" && i + 1 < argc) {
      inputs = std::stol(argv[++i]);
    } else if (argument == "--seed" && i + 1 < argc) {
      seed = std::stoull(argv[++i]);
    } else if (std::filesystem::is_regular_file(argument)) {
      corpus.push_back(read_file(argument));
    } else {
      for (const auto& entry : std::filesystem::recursive_directory_iterator(argument)) {
        if (entry.is_regular_file()) corpus.push_back(read_file(entry.path()));
      }
    }
  }
  if (corpus.empty()) corpus.push_back(Bytes());
  for (const Bytes& input : corpus) run(input);
  std::mt19937_64 random(seed);
  for (long k = 0; k < inputs; ++k) run(mutate(corpus, random));
  std::remove("fuzz-finding.bin");
  std::printf("%zu corpus files and %ld mutated inputs, no finding\n", corpus.size(), inputs);
  return 0;
}
