// libFuzzer target protocol: see tests/fuzz/target_recording.hpp.
#include "tests/fuzz/target_recording.hpp"

TA_FUZZ_TARGET(ta::fuzz::fuzzProtocol)
