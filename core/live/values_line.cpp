#include "core/live/values_line.hpp"

#include <charconv>
#include <cmath>
#include <vector>

namespace ta {

bool parseValuesLine(std::string_view line, int accelValues, Frame& frame) {
  std::vector<float> values;
  size_t at = 0;
  const auto isSeparator = [](char c) {
    return c == ' ' || c == ',' || c == ';' || c == '\t' || c == '\r';
  };
  while (at < line.size()) {
    while (at < line.size() && isSeparator(line[at]))
      ++at;
    if (at == line.size()) break;
    size_t end = at;
    while (end < line.size() && !isSeparator(line[end]))
      ++end;
    float v = 0;
    const char* first = line.data() + at;
    if (*first == '+') ++first;
    const auto r = std::from_chars(first, line.data() + end, v);
    if (r.ec != std::errc() || r.ptr != line.data() + end || !std::isfinite(v)) return false;
    values.push_back(v);
    at = end;
  }
  if (accelValues < 0 || int(values.size()) <= accelValues) return false;
  frame.type = FrameType::Samples;
  frame.accel.assign(values.end() - accelValues, values.end());
  values.resize(values.size() - size_t(accelValues));
  frame.pressure = std::move(values);
  return true;
}

}  // namespace ta
