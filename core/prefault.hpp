#pragma once
// First writes to fresh memory fault one 4 KB page at a time; on these VMs a fault costs a few
// microseconds, which was half of simulating the default study (257 MB of samples). Asking the
// kernel to map a buffer's pages in one call (MADV_POPULATE_WRITE, Linux 5.14) is several times
// cheaper. Only a hint: the contents are unchanged, and without kernel support nothing happens.
#include <cstddef>

namespace ta {

void prefaultForWriting(void* data, size_t bytes);

}  // namespace ta
