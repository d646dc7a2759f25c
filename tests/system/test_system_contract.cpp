// The command-line contract on inputs that already held before the system suite existed: kept
// here so that they keep holding.
#include "tests/system/harness.hpp"

namespace ta::system_test {
namespace {

TEST(SystemContract, CorpusIsReadByEveryCommand) {
  TA_REQUIRE_BINARY();
  const Corpus& c = corpus();
  Scratch s;
  expectSuccess(runTouchaffect({"info", c.study.string()}, s.dir()));
}

TEST(SystemContract, UnknownOptionIsAUsageError) {
  TA_REQUIRE_BINARY();
  Scratch s;
  const Outcome r =
      expectRefusedLeavingNothing({"cv", "--no-such-option"}, s.dir(), {"--no-such-option"});
  EXPECT_EQ(r.code, 2);
}

TEST(SystemContract, MissingStudyNamesTheFile) {
  TA_REQUIRE_BINARY();
  Scratch s;
  const Outcome r =
      expectRefusedLeavingNothing({"info", (s / "absent.h5").string()}, s.dir(), {"absent.h5"});
  EXPECT_EQ(r.code, 1);
}

TEST(SystemContract, TruncatedStudyIsRefusedAndKept) {
  TA_REQUIRE_BINARY();
  const Corpus& c = corpus();
  Scratch s;
  const std::string bytes = slurp(c.study);
  spit(s / "cut.h5", bytes.substr(0, bytes.size() / 2));
  expectRefusedLeavingNothing({"features", (s / "cut.h5").string(), "-o", (s / "f.csv").string()},
                              s.dir(), {"cut.h5"});
}

}  // namespace
}  // namespace ta::system_test
