#pragma once
// Shared by the libFuzzer targets (tests/fuzz/fuzz_*.cpp) and their replay in the normal test
// suite (tests/test_fuzz_regressions.cpp). Each target is a plain function taking the input bytes;
// it may throw ta::InputError (bad input, reported cleanly: that is the expected outcome for most
// fuzz inputs). Anything else escaping it is a finding: a crash, a sanitizer report, a different
// exception type (e.g. std::out_of_range, std::bad_alloc from a size that was not checked), or a
// broken invariant (checked with TA_FUZZ_CHECK).
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "core/error.hpp"

namespace ta::fuzz {

// A broken invariant on a successfully parsed input.
class InvariantViolation : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

#define TA_FUZZ_CHECK(cond)                                                                      \
  do {                                                                                           \
    if (!(cond))                                                                                 \
      throw ::ta::fuzz::InvariantViolation(std::string(__FILE__) + ":" +                         \
                                           std::to_string(__LINE__) + ": check failed: " #cond); \
  } while (0)

using TargetFn = void (*)(std::string_view data);

// A scratch directory for parsers that take paths; on tmpfs when there is one (fast, no disk I/O),
// one per process (libFuzzer -fork/-jobs run several processes), removed at exit.
struct ScratchDir {
  std::filesystem::path path;
  ScratchDir() {
    const std::filesystem::path base = std::filesystem::exists("/dev/shm")
                                           ? std::filesystem::path("/dev/shm")
                                           : std::filesystem::temp_directory_path();
    path = base / ("ta_fuzz_" + std::to_string(::getpid()));
    std::filesystem::create_directories(path);
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
};

inline const std::filesystem::path& scratchDir() {
  static const ScratchDir dir;
  return dir.path;
}

inline std::string writeScratch(const std::string& name, std::string_view bytes) {
  const std::string path = (scratchDir() / name).string();
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), std::streamsize(bytes.size()));
  return path;
}

// Multi-file inputs (a manifest and the trial files it names): sections separated by a line
// "%%". The separator is in each target's dictionary so the fuzzer finds it easily.
inline std::vector<std::string_view> splitSections(std::string_view data, size_t maxSections) {
  std::vector<std::string_view> out;
  static constexpr std::string_view kSep = "\n%%\n";
  while (out.size() + 1 < maxSections) {
    const size_t at = data.find(kSep);
    if (at == std::string_view::npos) break;
    out.push_back(data.substr(0, at + 1));  // keep the section's last newline
    data.remove_prefix(at + kSep.size());
  }
  out.push_back(data);
  return out;
}

// Runs a target as libFuzzer does: InputError is fine; anything else aborts with a message so
// libFuzzer saves the input as a crash artifact.
inline int runUnderFuzzer(TargetFn target, const uint8_t* data, size_t size) {
  try {
    target(std::string_view(reinterpret_cast<const char*>(data), size));
  } catch (const ta::InputError&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "\n*** fuzz finding: exception other than ta::InputError: %s\n", e.what());
    std::abort();
  } catch (...) {
    std::fprintf(stderr, "\n*** fuzz finding: unknown exception\n");
    std::abort();
  }
  return 0;
}

}  // namespace ta::fuzz

// One line per target file: defines libFuzzer's entry point for `fn`.
#define TA_FUZZ_TARGET(fn)                                                  \
  extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) { \
    return ::ta::fuzz::runUnderFuzzer(fn, data, size);                      \
  }
