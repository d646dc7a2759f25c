// libFuzzer target haart_frames: see tests/fuzz/target_files.hpp.
#include "tests/fuzz/target_files.hpp"

TA_FUZZ_TARGET(ta::fuzz::fuzzHaartFrames)
