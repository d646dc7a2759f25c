#pragma once
// Every file TouchAffect writes goes through here: written to a temporary file beside the target,
// flushed, then renamed over it, so an interrupted write leaves the previous file intact. A
// symlink is followed (its target is replaced, in the target's directory); a device or FIFO is
// written through, never replaced. Temporaries are named PATH.tmp.PID.N; a write to PATH removes
// those left by processes that no longer run (a killed writer's).
//
// Every file TouchAffect reads whole goes through `readFile`: only regular files, and only up to
// a size bound, so an endless stream (/dev/zero, a FIFO) or a huge file is a clear error instead
// of unbounded memory.
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace ta::io {

// Writes `bytes` to `path` atomically. Throws std::runtime_error naming the path on failure.
void writeFileAtomically(const std::string& path, std::string_view bytes);

// Writes every (path, bytes) pair, all or nothing: every temporary is written and flushed before
// any is renamed into place; on a failure every temporary is removed and no target is touched.
void writeFilesAtomically(const std::vector<std::pair<std::string, std::string>>& files);

// For writers that need a file name (HDF5, libpng): `write(tempPath)` creates the file at the
// temporary path; on success it is renamed to `path` (or copied through to a device or FIFO), on
// exception the temporary is removed.
void writeViaTemporary(const std::string& path,
                       const std::function<void(const std::string&)>& write);

// The file a write to `path` replaces: `path` with its symlinks followed (a dangling link gives
// the path it points to).
std::string writeTarget(const std::string& path);

// Size bounds of whole-file reads: small tables (a confusion or loss matrix, a layout, a survey)
// and everything else (manifests, trial recordings, feature tables, model bundles, images).
constexpr std::uint64_t kMaxTableBytes = std::uint64_t(64) << 20;
constexpr std::uint64_t kMaxInputBytes = std::uint64_t(1) << 30;

// Throws InputError naming `path` unless it is a regular file (after symlinks); `what` says what
// it was expected to be ("manifest", "model bundle"). A FIFO is refused, not opened.
void requireRegularFile(const std::string& path, const std::string& what = "file");

// Reads a whole regular file of at most `maxBytes`; throws InputError naming the path when it
// cannot be read, is not a regular file, or is larger.
std::string readFile(const std::string& path, std::uint64_t maxBytes = kMaxInputBytes,
                     const std::string& what = "file");

}  // namespace ta::io
