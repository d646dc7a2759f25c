// libFuzzer target survey: see tests/fuzz/target_csv.hpp.
#include "tests/fuzz/target_csv.hpp"

TA_FUZZ_TARGET(ta::fuzz::fuzzSurvey)
