// libFuzzer target study_h5: see tests/fuzz/target_files.hpp.
#include "tests/fuzz/target_files.hpp"

TA_FUZZ_TARGET(ta::fuzz::fuzzStudyH5)
