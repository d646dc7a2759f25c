#pragma once
// Every fuzz target, by name (fuzz_NAME.cpp; corpus in corpus/NAME, findings in regressions/NAME).
#include <vector>

#include "tests/fuzz/common.hpp"
#include "tests/fuzz/target_stream.hpp"

namespace ta::fuzz {

struct Target {
  const char* name;
  TargetFn fn;
};

inline std::vector<Target> allTargets() {
  return {
      {"stream_binary", fuzzStreamBinary},
      {"stream_text", fuzzStreamText},
  };
}

}  // namespace ta::fuzz
