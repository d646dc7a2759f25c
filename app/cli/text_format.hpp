#pragma once
// The text report's two formatting helpers, shared by its sections.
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

// A section title, underlined.
inline std::string heading(const std::string& title) {
  return "\n" + title + "\n" + std::string(title.size(), '=') + "\n";
}

}  // namespace ta::app
