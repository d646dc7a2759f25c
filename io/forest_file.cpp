#include "io/forest_file.hpp"

#include "io/atomic_file.hpp"

namespace ta::io {

void saveForest(const Forest& forest, const std::string& path) {
  writeFileAtomically(path, forest.serialize());
}

Forest loadForest(const std::string& path) {
  return Forest::deserialize(readFile(path, kMaxInputBytes, "forest file"), path);
}

}  // namespace ta::io
