#pragma once
// Every file TouchAffect writes goes through here: written to a temporary file beside the target,
// flushed, then renamed over it, so an interrupted write leaves the previous file intact.
#include <functional>
#include <string>
#include <string_view>

namespace ta::io {

// Writes `bytes` to `path` atomically. Throws std::runtime_error naming the path on failure.
void writeFileAtomically(const std::string& path, std::string_view bytes);

// For writers that need a file name (HDF5, libpng): `write(tempPath)` creates the file at the
// temporary path; on success it is renamed to `path`, on exception the temporary is removed.
void writeViaTemporary(const std::string& path,
                       const std::function<void(const std::string&)>& write);

// Reads a whole file; throws InputError naming the path when it cannot be read.
std::string readFile(const std::string& path);

}  // namespace ta::io
