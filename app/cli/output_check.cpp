#include "app/cli/output_check.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>

#include "core/error.hpp"
#include "io/atomic_file.hpp"

namespace ta::app {
namespace {
namespace fs = std::filesystem;

std::string shown(const fs::path& dir) {
  return dir.empty() ? "." : dir.string();
}

// Creates and removes a probe file in `dir`; returns an empty string or why it failed.
std::string probe(const fs::path& dir) {
  static std::atomic<int> counter{0};
  const fs::path p =
      (dir.empty() ? fs::path(".") : dir) /
      (".touchaffect-probe." + std::to_string(::getpid()) + "." + std::to_string(counter++));
  const int fd = ::open(p.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0600);
  if (fd < 0) return std::strerror(errno);
  ::close(fd);
  ::unlink(p.c_str());
  return "";
}

void checkWritableDirectory(const std::string& target, const fs::path& dir,
                            const std::string& option) {
  std::error_code ec;
  if (!dir.empty() && !fs::exists(dir, ec))
    throw InputError(target, "the directory '" + shown(dir) + "' does not exist (" + option + ")");
  if (!dir.empty() && !fs::is_directory(dir, ec))
    throw InputError(target, "'" + shown(dir) + "' is not a directory (" + option + ")");
  if (const std::string why = probe(dir); !why.empty())
    throw InputError(target, "cannot write into the directory '" + shown(dir) + "': " + why + " (" +
                                 option + ")");
}

}  // namespace

void checkOutputFile(const std::string& path, const std::string& option,
                     const std::vector<std::string>& inputs) {
  if (path.empty() || path == "-") return;
  checkNotAnInput(path, option, inputs);
  std::error_code ec;
  if (fs::is_directory(path, ec))
    throw InputError(path, "is a directory; expected a file to write (" + option + ")");
  const std::string target = io::writeTarget(path);
  const fs::file_status status = fs::status(target, ec);
  if (fs::is_character_file(status) || fs::is_block_file(status) || fs::is_fifo(status)) {
    if (::access(target.c_str(), W_OK) != 0)
      throw InputError(path,
                       std::string("cannot write: ") + std::strerror(errno) + " (" + option + ")");
    return;  // written through, nothing is created beside it
  }
  if (fs::exists(status) && !fs::is_regular_file(status))
    throw InputError(path, "is not a regular file, a device or a FIFO; expected a file to write (" +
                               option + ")");
  checkWritableDirectory(path, fs::path(target).parent_path(), option);
}

void checkOutputFile(const std::string& path, const std::string& option) {
  checkOutputFile(path, option, {});
}

void checkNotAnInput(const std::string& path, const std::string& option,
                     const std::vector<std::string>& inputs) {
  if (path.empty() || path == "-") return;
  for (const std::string& input : inputs) {
    std::error_code ec;
    if (input.empty() || input == "-" || !fs::is_regular_file(input, ec)) continue;
    if (fs::equivalent(path, input, ec))
      throw InputError(path, "is the input file '" + input +
                                 "'; writing it would destroy the input, choose another path (" +
                                 option + ")");
  }
}

void checkOutputDirectory(const std::string& dir, const std::string& option) {
  if (dir.empty()) return;
  std::error_code ec;
  if (fs::exists(dir, ec)) {
    if (!fs::is_directory(dir, ec))
      throw InputError(dir, "exists and is not a directory; expected a directory to write into (" +
                                option + ")");
    checkWritableDirectory(dir, dir, option);
    return;
  }
  // Created later: the nearest existing ancestor must take new entries.
  fs::path up = fs::path(dir).parent_path();
  while (!up.empty() && !fs::exists(up, ec))
    up = up.parent_path();
  if (!up.empty() && !fs::is_directory(up, ec))
    throw InputError(
        dir, "cannot be created: '" + up.string() + "' is not a directory (" + option + ")");
  if (const std::string why = probe(up); !why.empty())
    throw InputError(dir, "cannot be created in '" + shown(up) + "': " + why + " (" + option + ")");
}

}  // namespace ta::app
