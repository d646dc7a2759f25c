// libFuzzer target haart_folder: see tests/fuzz/target_files.hpp.
#include "tests/fuzz/target_files.hpp"

TA_FUZZ_TARGET(ta::fuzz::fuzzHaartFolder)
