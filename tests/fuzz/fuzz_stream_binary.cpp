// libFuzzer target: the binary live-stream decoder (TCP chunking and UDP datagrams).
#include "tests/fuzz/target_stream.hpp"

TA_FUZZ_TARGET(ta::fuzz::fuzzStreamBinary)
