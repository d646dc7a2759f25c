// glibc malloc settings for the app's frame loop, applied before main() in every program that
// links app_lib whole (touchaffect, bench_frame, the GUI tests; CMakeLists WHOLE_ARCHIVE).
//
// Why: Mesa's llvmpipe takes its per-frame bin data in 64 KiB blocks from the main heap (~60 a
// frame on the FSR map at 1280x800) and frees them once the frame is rasterised. With glibc's
// default trim threshold (128 KiB) those frees could shrink the heap with brk() every frame and the
// next frame faulted the same pages back in: 6-16 ms of UI-thread CPU a frame on this VM in
// bench/bench_frame (ui_cpu_ms 8.5-18 -> 1.75-2.6 with a raised trim threshold via
// GLIBC_TUNABLES). Keeping up to 64 MiB of free memory at the heap's top ends it. Setting the trim
// threshold switches off glibc's adaptive mmap threshold, so that one is pinned too (32 MiB, the
// adaptive scheme's ceiling): large buffers keep coming from the heap and are reused, not
// mapped and faulted in afresh on every allocation. TOUCHAFFECT_MALLOC_DEFAULTS=1 keeps glibc's
// defaults (to measure the difference).
#include <malloc.h>

#include <cstdlib>

namespace {

const bool kMallocTuned = [] {
  if (std::getenv("TOUCHAFFECT_MALLOC_DEFAULTS")) return false;
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 64 << 20);
  return true;
}();

}  // namespace
