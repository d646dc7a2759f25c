#include "io/atomic_file.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include "core/error.hpp"

namespace ta::io {
namespace {
namespace fs = std::filesystem;

std::string temporaryPathFor(const std::string& path) {
  static std::atomic<unsigned> counter{0};
  return path + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
}

[[noreturn]] void fail(const std::string& path, const std::string& what, int error = errno) {
  throw std::runtime_error("cannot write " + path + ": " + what + " (" + std::strerror(error) +
                           ")");
}

void syncPath(const std::string& path, int flags = O_RDONLY) {
  const int fd = ::open(path.c_str(), flags | O_CLOEXEC);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

void syncDirectoryOf(const std::string& path) {
  const std::string dir = fs::path(path).parent_path().string();
  syncPath(dir.empty() ? "." : dir, O_RDONLY | O_DIRECTORY);
}

// What a write finds at its (symlink-followed) target.
enum class TargetKind { Missing, Regular, Special, Unwritable };

TargetKind kindOf(const std::string& target) {
  struct stat st {};
  if (::stat(target.c_str(), &st) != 0) return TargetKind::Missing;
  if (S_ISREG(st.st_mode)) return TargetKind::Regular;
  if (S_ISCHR(st.st_mode) || S_ISBLK(st.st_mode) || S_ISFIFO(st.st_mode))
    return TargetKind::Special;
  return TargetKind::Unwritable;  // a directory or a socket
}

std::string kindName(mode_t mode) {
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

void writeAll(int fd, const char* data, size_t size, const std::string& path) {
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) fail(path, "write failed", n < 0 ? errno : ENOSPC);
    data += n;
    size -= size_t(n);
  }
}

// Opens a device or FIFO for writing through it. A FIFO that no process reads is refused at
// once (O_NONBLOCK) instead of waiting for a reader forever.
int openThrough(const std::string& path) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0 && errno == ENXIO) fail(path, "a FIFO that no process is reading", ENXIO);
  if (fd < 0) fail(path, "cannot open for writing");
  ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
  return fd;
}

void writeThrough(const std::string& path, std::string_view bytes) {
  const int fd = openThrough(path);
  try {
    writeAll(fd, bytes.data(), bytes.size(), path);
  } catch (...) {
    ::close(fd);
    throw;
  }
  if (::close(fd) != 0) fail(path, "close failed");
}

// Copies a finished temporary file through to a device or FIFO.
void copyThrough(const std::string& temp, const std::string& path) {
  const int in = ::open(temp.c_str(), O_RDONLY | O_CLOEXEC);
  if (in < 0) fail(path, "cannot reopen the temporary file " + temp);
  const int out = ::open(path.c_str(), O_WRONLY | O_NONBLOCK | O_CLOEXEC);
  if (out < 0) {
    const int error = errno;
    ::close(in);
    fail(path, error == ENXIO ? "a FIFO that no process is reading" : "cannot open for writing",
         error);
  }
  ::fcntl(out, F_SETFL, ::fcntl(out, F_GETFL) & ~O_NONBLOCK);
  char buffer[1 << 16];
  try {
    for (;;) {
      const ssize_t n = ::read(in, buffer, sizeof buffer);
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) fail(path, "cannot read the temporary file " + temp);
      if (n == 0) break;
      writeAll(out, buffer, size_t(n), path);
    }
  } catch (...) {
    ::close(in);
    ::close(out);
    throw;
  }
  ::close(in);
  if (::close(out) != 0) fail(path, "close failed");
}

// "PID.N" of a temporary's name; 0 when `suffix` is not of that form.
pid_t temporaryOwner(const std::string& suffix) {
  const size_t dot = suffix.find('.');
  if (dot == 0 || dot == std::string::npos || dot + 1 == suffix.size()) return 0;
  for (size_t i = 0; i < suffix.size(); ++i)
    if (i != dot && (suffix[i] < '0' || suffix[i] > '9')) return 0;
  if (dot > 9) return 0;
  return pid_t(std::stol(suffix.substr(0, dot)));
}

// Removes the temporaries of `target` (TARGET.tmp.PID.N) left by processes that no longer run.
void removeStaleTemporaries(const std::string& target) {
  const fs::path p(target);
  const std::string dir = p.parent_path().empty() ? "." : p.parent_path().string();
  const std::string prefix = p.filename().string() + ".tmp.";
  DIR* d = ::opendir(dir.c_str());
  if (!d) return;
  while (const dirent* e = ::readdir(d)) {
    const std::string name = e->d_name;
    if (name.compare(0, prefix.size(), prefix) != 0) continue;
    const pid_t owner = temporaryOwner(name.substr(prefix.size()));
    if (owner <= 0 || owner == ::getpid()) continue;
    if (::kill(owner, 0) == 0 || errno != ESRCH) continue;  // alive (or not ours to tell)
    const std::string stale = (fs::path(dir) / name).string();
    struct stat st {};
    if (::lstat(stale.c_str(), &st) == 0 && S_ISREG(st.st_mode)) ::unlink(stale.c_str());
  }
  ::closedir(d);
}

}  // namespace

std::string writeTarget(const std::string& path) {
  fs::path p(path);
  for (int depth = 0; depth < 40; ++depth) {
    std::error_code ec;
    if (!fs::is_symlink(fs::symlink_status(p, ec))) return p.string();
    const fs::path link = fs::read_symlink(p, ec);
    if (ec) return p.string();
    p = link.is_absolute() ? link : p.parent_path() / link;
  }
  return p.string();  // a symlink loop: the write fails on it with the system's message
}

void writeViaTemporary(const std::string& path,
                       const std::function<void(const std::string&)>& write) {
  const std::string target = writeTarget(path);
  const TargetKind kind = kindOf(target);
  if (kind == TargetKind::Unwritable) fail(path, "not a regular file, a device or a FIFO", EISDIR);
  // A device or FIFO is written through: the file is made in the temporary directory first.
  const std::string temp =
      kind == TargetKind::Special
          ? temporaryPathFor((fs::temp_directory_path() / "touchaffect-output").string())
          : temporaryPathFor(target);
  if (kind != TargetKind::Special) removeStaleTemporaries(target);
  try {
    write(temp);
    if (kind == TargetKind::Special) {
      copyThrough(temp, target);
      std::remove(temp.c_str());
      return;
    }
    syncPath(temp);
    if (std::rename(temp.c_str(), target.c_str()) != 0) fail(path, "rename failed");
  } catch (...) {
    std::remove(temp.c_str());
    throw;
  }
  syncDirectoryOf(target);
}

void writeFileAtomically(const std::string& path, std::string_view bytes) {
  const std::string target = writeTarget(path);
  if (kindOf(target) == TargetKind::Special) return writeThrough(target, bytes);
  writeViaTemporary(path, [&](const std::string& temp) {
    FILE* f = std::fopen(temp.c_str(), "wb");
    if (!f) fail(path, "cannot create temporary file");
    const bool ok = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
    const int error = errno;
    if (std::fclose(f) != 0) fail(path, "short write");
    if (!ok) fail(path, "short write", error);
  });
}

void writeFilesAtomically(const std::vector<std::pair<std::string, std::string>>& files) {
  std::vector<std::pair<std::string, std::string>> staged;  // (temporary, target)
  try {
    for (const auto& [path, bytes] : files) {
      const std::string target = writeTarget(path);
      if (kindOf(target) != TargetKind::Regular && kindOf(target) != TargetKind::Missing)
        fail(path, "not a regular file", EINVAL);
      removeStaleTemporaries(target);
      const std::string temp = temporaryPathFor(target);
      staged.emplace_back(temp, target);
      const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
      if (fd < 0) fail(path, "cannot create temporary file");
      try {
        writeAll(fd, bytes.data(), bytes.size(), path);
        if (::fsync(fd) != 0) fail(path, "fsync failed");
      } catch (...) {
        ::close(fd);
        throw;
      }
      if (::close(fd) != 0) fail(path, "close failed");
    }
  } catch (...) {
    for (const auto& s : staged)
      std::remove(s.first.c_str());
    throw;
  }
  for (size_t i = 0; i < staged.size(); ++i)
    if (std::rename(staged[i].first.c_str(), staged[i].second.c_str()) != 0) {
      const int error = errno;
      for (size_t j = i; j < staged.size(); ++j)
        std::remove(staged[j].first.c_str());
      fail(files[i].first, "rename failed", error);
    }
  for (const auto& s : staged)
    syncDirectoryOf(s.second);
}

void requireRegularFile(const std::string& path, const std::string& what) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0)
    throw InputError(path, "cannot open the " + what + " (" + std::strerror(errno) + ")");
  if (!S_ISREG(st.st_mode))
    throw InputError(path,
                     "is " + kindName(st.st_mode) + ", not a regular file; expected a " + what);
}

std::string readFile(const std::string& path, std::uint64_t maxBytes, const std::string& what) {
  requireRegularFile(path, what);
  // O_NONBLOCK: should the path have become a FIFO since, opening it does not wait for a writer.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0)
    throw InputError(path,
                     "cannot open file for reading (" + std::string(std::strerror(errno)) + ")");
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    throw InputError(path,
                     "is " + kindName(st.st_mode) + ", not a regular file; expected a " + what);
  }
  const auto tooLarge = [&] {
    ::close(fd);
    return InputError(
        path, "is larger than " + std::to_string(maxBytes >> 20) + " MiB, the limit for a " + what);
  };
  if (uint64_t(st.st_size) > maxBytes) throw tooLarge();
  // Read straight into the result; the bound holds even when the size said nothing (/proc) or
  // the file grows meanwhile.
  std::string bytes(size_t(st.st_size), '\0');
  size_t have = 0;
  for (;;) {
    if (have == bytes.size())
      bytes.resize(size_t(std::min<uint64_t>(std::max<size_t>(2 * have, 1 << 16), maxBytes + 1)));
    const ssize_t n = ::read(fd, bytes.data() + have, bytes.size() - have);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int error = errno;
      ::close(fd);
      throw InputError(path, "cannot read the " + what + " (" + std::strerror(error) + ")");
    }
    if (n == 0) break;
    have += size_t(n);
    if (have > maxBytes) throw tooLarge();
  }
  bytes.resize(have);
  ::close(fd);
  return bytes;
}

}  // namespace ta::io
