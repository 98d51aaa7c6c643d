// The plain driver of the fuzz targets for the normal (GCC, no libFuzzer)
// build: replays every file of the given corpus folders through
// LLVMFuzzerTestOneInput, then a bounded, seeded set of variants of each (every
// prefix of the first 256 bytes, and byte flips, insertions and deletions), so
// CTest catches a crash or an abort on the committed seeds and their near
// neighbours without a sanitizer build (docs/operations.md "Fuzzing").
// Usage: <target>_fuzz_replay [--variants N] DIR_OR_FILE...
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

namespace {

void Run(const std::string& bytes) {
  // A copy of exactly `size` bytes, so reading past the end is as visible to a
  // checker (valgrind, a debug allocator) as under libFuzzer.
  std::vector<uint8_t> copy(bytes.begin(), bytes.end());
  LLVMFuzzerTestOneInput(copy.data(), copy.size());
}

std::string Mutate(const std::string& seed, std::mt19937& rng) {
  std::string s = seed;
  const int edits = 1 + static_cast<int>(rng() % 4);
  for (int k = 0; k < edits; ++k) {
    const size_t at = s.empty() ? 0 : rng() % (s.size() + 1);
    switch (rng() % 4) {
      case 0:  // Flip a byte.
        if (!s.empty()) s[std::min(at, s.size() - 1)] ^= static_cast<char>(1 + rng() % 255);
        break;
      case 1:  // Insert an interesting byte.
        s.insert(s.begin() + static_cast<std::ptrdiff_t>(at), "\0\xff\n -9e.:{}[]\"#"[rng() % 15]);
        break;
      case 2:  // Delete a run.
        if (at < s.size()) s.erase(at, 1 + rng() % 8);
        break;
      default:  // Duplicate a run.
        if (at < s.size()) s.insert(at, s.substr(at, 1 + rng() % 16));
        break;
    }
  }
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  int variants = 64;
  std::vector<std::filesystem::path> files;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--variants" && i + 1 < argc) {
      variants = std::atoi(argv[++i]);
      continue;
    }
    std::error_code ec;
    if (std::filesystem::is_directory(arg, ec)) {
      for (const auto& entry : std::filesystem::directory_iterator(arg)) {
        if (entry.is_regular_file()) files.push_back(entry.path());
      }
    } else if (std::filesystem::is_regular_file(arg, ec)) {
      files.emplace_back(arg);
    } else {
      std::fprintf(stderr, "replay: %s: no such file or folder\n", arg.c_str());
      return 2;
    }
  }
  if (files.empty()) {
    std::fprintf(stderr, "replay: no corpus files given (usage: %s [--variants N] DIR...)\n",
                 argv[0]);
    return 2;
  }
  std::sort(files.begin(), files.end());
  size_t runs = 0;
  for (const auto& path : files) {
    std::ifstream in(path, std::ios::binary);
    const std::string seed((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    Run(seed);
    ++runs;
    for (size_t n = 0; n < std::min<size_t>(seed.size(), 256); ++n) {
      Run(seed.substr(0, n));
      ++runs;
    }
    std::mt19937 rng(static_cast<uint32_t>(std::hash<std::string>()(path.filename().string())));
    for (int k = 0; k < variants; ++k) {
      Run(Mutate(seed, rng));
      ++runs;
    }
  }
  std::printf("replay: %zu files, %zu inputs, no crash\n", files.size(), runs);
  return 0;
}
