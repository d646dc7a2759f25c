#pragma once
// The instruction-set level the engine's kernels use: the highest the CPU supports, capped by the
// environment variable TOUCHAFFECT_ISA (portable, avx2, avx512 or avx512vbmi2), so that one
// machine can run the whole suite at every level. Every level grows the same trees; only the
// speed differs. Chosen once, at the first call.
#include <string>

namespace ta {

enum class Isa { Portable = 0, Avx2 = 1, Avx512 = 2, Avx512Vbmi2 = 3 };

// The level in use.
Isa isaLevel();
// The highest level this CPU supports (no cap).
Isa isaSupported();
// "portable", "avx2", "avx512", "avx512vbmi2".
const char* isaName(Isa isa);
// Checks TOUCHAFFECT_ISA: throws InputError naming it when it is set to an unknown level.
void checkIsaCap();

}  // namespace ta
