#pragma once
// A forest as a file: its versioned binary form (Forest::serialize), written atomically.
#include <string>

#include "core/forest/forest.hpp"

namespace ta::io {

void saveForest(const Forest& forest, const std::string& path);
// Rejects corrupt, truncated or foreign files, and what is not a regular file, with InputError.
Forest loadForest(const std::string& path);

}  // namespace ta::io
