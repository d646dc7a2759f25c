// libFuzzer target live_model: see tests/fuzz/target_models.hpp.
#include "tests/fuzz/target_models.hpp"

TA_FUZZ_TARGET(ta::fuzz::fuzzLiveModel)
