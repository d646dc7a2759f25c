#pragma once
// Fail-fast checks of a command's destinations, run before its long work (simulating, importing,
// training, extracting): an output that cannot be written is an InputError naming it (exit 1)
// instead of minutes of work thrown away. Nothing existing is touched: the check creates and
// removes a probe file beside the target (which, unlike access(), also catches read-only mounts
// and holds for root); the real write still goes through io::writeViaTemporary.
#include <string>
#include <vector>

namespace ta::app {

// `path` will be written as a file (replacing any existing one): its directory must exist and be
// writable, and `path` must not be a directory. A symlink is judged by its target; a device or
// FIFO (written through, never replaced) must be writable. `option` (e.g. "-o") is named in the
// message. An empty path or "-" (stdout) passes. With `inputs`, also checkNotAnInput.
void checkOutputFile(const std::string& path, const std::string& option,
                     const std::vector<std::string>& inputs);
void checkOutputFile(const std::string& path, const std::string& option);

// Writing `path` must not replace one of the command's `inputs`: refused when it is the same file
// (same device and inode: through symlinks and hard links, however the path is spelled).
// Inputs that do not exist, and directories, are skipped.
void checkNotAnInput(const std::string& path, const std::string& option,
                     const std::vector<std::string>& inputs);

// Files will be written into `dir`, which is created if missing: it must be a directory, or its
// nearest existing ancestor must be a writable directory.
void checkOutputDirectory(const std::string& dir, const std::string& option);

}  // namespace ta::app
