// libFuzzer target: the text (stdin) live-stream decoder and parseFrameText.
#include "tests/fuzz/target_stream.hpp"

TA_FUZZ_TARGET(ta::fuzz::fuzzStreamText)
