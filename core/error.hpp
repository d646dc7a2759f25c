#pragma once
// Errors that reach the user. Every one names where (file, line/row, column or HDF5 path) and what
// was expected, so a researcher can fix the input without reading code.
#include <cstdio>
#include <stdexcept>
#include <string>

namespace ta {

// Bad input: a file or value the user supplied. Reported with exit code 1, never a crash.
class InputError : public std::runtime_error {
 public:
  // `where` is e.g. "study/manifest.csv:12, column 'gesture'" or "study.h5:/trials/0003/pressure".
  InputError(std::string where, const std::string& what)
      : std::runtime_error(where.empty() ? what : where + ": " + what), where_(std::move(where)) {}
  const std::string& where() const { return where_; }

 private:
  std::string where_;
};

// A long computation stopped by the user (Cancel in the GUI, or a newer request superseding it).
class Cancelled : public std::runtime_error {
 public:
  Cancelled() : std::runtime_error("cancelled") {}
};

// A number as messages and descriptions show it: six significant digits (what `ostream << v`
// writes), e.g. "0.3", "1e-06".
inline std::string messageNumber(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", v);
  return text;
}

}  // namespace ta
