#pragma once
// The text report's formatting helpers, shared by its sections.
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <string>

namespace ta::app {

// printf into a std::string (a report line is far shorter than the buffer).
inline std::string fmt(const char* format, ...) __attribute__((format(printf, 1, 2)));
inline std::string fmt(const char* format, ...) {
  char buffer[512];
  va_list args;
  va_start(args, format);
  std::vsnprintf(buffer, sizeof buffer, format, args);
  va_end(args);
  return buffer;
}

// A value or a dash when undefined, right-aligned in `width`.
inline std::string num(double v, int width, int decimals = 3) {
  if (!std::isfinite(v)) return fmt("%*s", width, "-");
  if (std::abs(v) < 0.5 * std::pow(10.0, -decimals)) v = 0;  // no "-0.0"
  return fmt("%*.*f", width, decimals, v);
}

// A fraction as a percentage, or a dash, right-aligned in `width`.
inline std::string pct(double v, int width) {
  if (!std::isfinite(v)) return fmt("%*s", width, "-");
  return fmt("%*.1f%%", width - 1, 100.0 * v);
}

// A section title, underlined.
inline std::string heading(const std::string& title) {
  return "\n" + title + "\n" + std::string(title.size(), '=') + "\n";
}

}  // namespace ta::app
