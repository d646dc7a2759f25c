// Replays every fuzz target's seed corpus (tests/fuzz/corpus/NAME) and every input that once
// crashed it (tests/fuzz/regressions/NAME) through the same target functions libFuzzer runs, in the
// normal test suite (and under ASan+UBSan in scripts/ci_sanitizers.sh). Inputs of findings not yet
// fixed live in tests/fuzz/regressions/known/NAME and are replayed by a DISABLED_ test.
//
// The seed corpora are written by a disabled test from the library's own writers:
//   build/test_fuzz_regressions --gtest_also_run_disabled_tests --gtest_filter='*WriteSeedCorpora'
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "tests/fuzz/seeds.hpp"
#include "tests/fuzz/targets.hpp"

namespace fs = std::filesystem;

namespace ta::fuzz {
namespace {

const fs::path kFuzzDir = fs::path(TOUCHAFFECT_SOURCE_DIR) / "tests" / "fuzz";

std::vector<fs::path> filesIn(const fs::path& dir) {
  std::vector<fs::path> out;
  if (!fs::is_directory(dir)) return out;
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.is_regular_file()) out.push_back(entry.path());
  std::sort(out.begin(), out.end());
  return out;
}

std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// Runs one input; a failure names the file so it can be replayed under the fuzzer binary.
// Returns true when the input was accepted (parsed without InputError).
bool replay(const Target& target, const fs::path& file) {
  const std::string data = slurp(file);
  try {
    target.fn(data);
    return true;
  } catch (const ta::InputError&) {
    // Expected for malformed inputs.
  } catch (const std::exception& e) {
    ADD_FAILURE() << target.name << " on " << file << ": " << e.what();
  } catch (...) {
    ADD_FAILURE() << target.name << " on " << file << ": unknown exception";
  }
  return false;
}

class FuzzReplay : public ::testing::TestWithParam<Target> {};

TEST_P(FuzzReplay, SeedCorpusAndRegressionsRunCleanly) {
  const Target& target = GetParam();
  const auto seeds = filesIn(kFuzzDir / "corpus" / target.name);
  const auto regressions = filesIn(kFuzzDir / "regressions" / target.name);
  for (const auto& f : seeds)
    replay(target, f);
  for (const auto& f : regressions)
    replay(target, f);
  // Every target ships a seed corpus: an empty one would make this test vacuous.
  EXPECT_FALSE(seeds.empty()) << "no seed corpus in tests/fuzz/corpus/" << target.name;
}

// Inputs of open findings (reported to the owner, not fixed yet). Enable to reproduce.
TEST_P(FuzzReplay, DISABLED_KnownOpenFindings) {
  const Target& target = GetParam();
  for (const auto& f : filesIn(kFuzzDir / "regressions" / "known" / target.name))
    replay(target, f);
}

INSTANTIATE_TEST_SUITE_P(Targets, FuzzReplay, ::testing::ValuesIn(allTargets()),
                         [](const auto& param) { return std::string(param.param.name); });

// Maintenance: regenerates tests/fuzz/corpus/* from the library's own writers.
TEST(FuzzSeeds, DISABLED_WriteSeedCorpora) {
  writeSeedCorpora(kFuzzDir / "corpus",
                   fs::path(TOUCHAFFECT_SOURCE_DIR) / "tests" / "data" / "example");
  for (const Target& t : allTargets())
    EXPECT_FALSE(filesIn(kFuzzDir / "corpus" / t.name).empty()) << t.name;
}

}  // namespace
}  // namespace ta::fuzz
