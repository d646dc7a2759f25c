#pragma once
// The error of a failed system call (open, read, socket, ...): what was being done, and errno's
// text.
#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <string>

namespace ta::io {

inline std::runtime_error systemError(const std::string& what) {
  return std::runtime_error(what + ": " + std::strerror(errno));
}

}  // namespace ta::io
