#include "core/isa.hpp"

#include <algorithm>
#include <cstdlib>
#include <optional>
#include <string_view>

#include "core/error.hpp"

namespace ta {
namespace {

constexpr const char* kNames[] = {"portable", "avx2", "avx512", "avx512vbmi2"};

std::optional<Isa> parseIsa(std::string_view name) {
  for (int level = 0; level < 4; ++level)
    if (name == kNames[level]) return Isa(level);
  return std::nullopt;
}

// The cap named by TOUCHAFFECT_ISA, or the highest level when it is unset or unknown (main
// reports an unknown value through checkIsaCap before any kernel runs).
Isa capFromEnvironment() {
  const char* value = std::getenv("TOUCHAFFECT_ISA");
  if (!value || !*value) return Isa::Avx512Vbmi2;
  return parseIsa(value).value_or(Isa::Avx512Vbmi2);
}

}  // namespace

Isa isaSupported() {
  static const Isa supported = [] {
#if defined(__x86_64__) || defined(__i386__)
    if (!__builtin_cpu_supports("avx2")) return Isa::Portable;
    const bool avx512 = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512cd") &&
                        __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512dq") &&
                        __builtin_cpu_supports("avx512vl") &&
                        __builtin_cpu_supports("avx512vpopcntdq");
    if (!avx512) return Isa::Avx2;
    const bool vbmi2 = __builtin_cpu_supports("avx512vbmi") &&
                       __builtin_cpu_supports("avx512vbmi2") &&
                       __builtin_cpu_supports("avx512bitalg");
    return vbmi2 ? Isa::Avx512Vbmi2 : Isa::Avx512;
#else
    return Isa::Portable;
#endif
  }();
  return supported;
}

Isa isaLevel() {
  static const Isa level = std::min(isaSupported(), capFromEnvironment());
  return level;
}

const char* isaName(Isa isa) {
  return kNames[int(isa)];
}

void checkIsaCap() {
  const char* value = std::getenv("TOUCHAFFECT_ISA");
  if (value && *value && !parseIsa(value))
    throw InputError("TOUCHAFFECT_ISA", "'" + std::string(value) +
                                            "' is not a level; expected portable, avx2, avx512 "
                                            "or avx512vbmi2");
}

}  // namespace ta
