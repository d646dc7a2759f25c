// The forest's versioned binary form (io/forest_file.hpp writes and reads it as a file): a header
// (magic, version, counts, OOB error, flags), the importances, the trees' nodes, an FNV-1a
// checksum of all before it.
#include <cmath>
#include <cstring>
#include <string>

#include "core/error.hpp"
#include "core/forest/model.hpp"

namespace ta {
namespace {

using detail::kLeaf;
using detail::kMaxClasses;
using detail::Node;

constexpr char kMagic[8] = {'T', 'A', 'F', 'O', 'R', 'E', 'S', 'T'};
constexpr uint32_t kFormatVersion = 1;

uint64_t fnv1a(const char* data, size_t size) {
  uint64_t h = 0xcbf29ce484222325ull;
  for (size_t i = 0; i < size; ++i) {
    h ^= uint8_t(data[i]);
    h *= 0x100000001b3ull;
  }
  return h;
}

template <typename T>
void put(std::string& out, const T& v) {
  out.append(reinterpret_cast<const char*>(&v), sizeof(T));
}

class Reader {
 public:
  Reader(const std::string& bytes, size_t end, const std::string& source)
      : bytes_(bytes), end_(end), source_(source) {}
  template <typename T>
  T get(const char* what) {
    need(sizeof(T), what);
    T v;
    std::memcpy(&v, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  void need(size_t n, const char* what) const {
    if (end_ - pos_ < n)
      throw InputError(source_, std::string("truncated forest file: ") + what + " at byte " +
                                    std::to_string(pos_) + " needs " + std::to_string(n) +
                                    " bytes, " + std::to_string(end_ - pos_) + " left");
  }
  size_t remaining() const { return end_ - pos_; }
  size_t pos() const { return pos_; }
  void read(void* dst, size_t n, const char* what) {
    need(n, what);
    std::memcpy(dst, bytes_.data() + pos_, n);
    pos_ += n;
  }

 private:
  const std::string& bytes_;
  size_t end_;
  size_t pos_ = 0;
  const std::string& source_;
};

}  // namespace

std::string Forest::serialize() const {
  const Impl& m = *impl_;
  std::string out;
  out.append(kMagic, sizeof(kMagic));
  put(out, kFormatVersion);
  put(out, uint32_t(m.classes));
  put(out, uint32_t(m.features));
  put(out, uint32_t(m.trees.size()));
  put(out, m.oobError);
  put(out, uint32_t(m.permutation.empty() ? 0 : 1));
  for (double v : m.impurity)
    put(out, v);
  if (m.impurity.size() != size_t(m.features))
    for (size_t i = m.impurity.size(); i < size_t(m.features); ++i)
      put(out, 0.0);
  for (double v : m.permutation)
    put(out, v);
  for (const detail::Tree& tree : m.trees) {
    put(out, uint32_t(tree.nodes.size()));
    for (const Node& node : tree.nodes) {
      put(out, node.threshold);
      put(out, node.feature);
      put(out, node.bin);
      put(out, node.reserved);
      put(out, node.left);
    }
  }
  put(out, fnv1a(out.data(), out.size()));
  return out;
}

Forest Forest::deserialize(const std::string& bytes, const std::string& source) {
  if (bytes.size() < sizeof(kMagic) || std::memcmp(bytes.data(), kMagic, sizeof(kMagic)) != 0)
    throw InputError(source, "not a TouchAffect forest file (magic 'TAFOREST' missing)");
  if (bytes.size() < sizeof(kMagic) + 4 + 8)
    throw InputError(source, "truncated forest file (" + std::to_string(bytes.size()) + " bytes)");
  uint32_t version;
  std::memcpy(&version, bytes.data() + sizeof(kMagic), 4);
  if (version > kFormatVersion)
    throw InputError(source, "forest file format version " + std::to_string(version) +
                                 " is newer than this build supports (" +
                                 std::to_string(kFormatVersion) + ")");
  if (version == 0) throw InputError(source, "forest file format version 0 is invalid");
  const size_t body = bytes.size() - 8;
  uint64_t stored;
  std::memcpy(&stored, bytes.data() + body, 8);
  if (stored != fnv1a(bytes.data(), body))
    throw InputError(source, "forest file is corrupt or truncated (checksum mismatch)");

  Reader r(bytes, body, source);
  r.need(sizeof(kMagic) + 4, "header");
  char magic[8];
  r.read(magic, 8, "magic");
  r.get<uint32_t>("version");
  const uint32_t classes = r.get<uint32_t>("class count");
  const uint32_t features = r.get<uint32_t>("feature count");
  const uint32_t trees = r.get<uint32_t>("tree count");
  const double oob = r.get<double>("OOB error");
  const uint32_t hasPerm = r.get<uint32_t>("flags");
  if (classes < 1 || classes > kMaxClasses)
    throw InputError(source, "class count " + std::to_string(classes) + " out of range (1.." +
                                 std::to_string(kMaxClasses) + ")");
  if (features < 1 || features >= kLeaf)
    throw InputError(source, "feature count " + std::to_string(features) + " out of range");
  if (trees < 1) throw InputError(source, "forest has no trees");
  if (hasPerm > 1) throw InputError(source, "unknown flags " + std::to_string(hasPerm));
  // Sizes are checked against the bytes present before anything is allocated.
  const size_t importanceBytes = size_t(features) * 8 * (hasPerm ? 2 : 1);
  r.need(importanceBytes, "feature importances");
  if (r.remaining() - importanceBytes < size_t(trees) * (4 + sizeof(Node)))
    throw InputError(source, std::to_string(trees) + " trees cannot fit in the " +
                                 std::to_string(r.remaining()) + " bytes left");
  Forest forest;
  Impl& m = *forest.impl_;
  m.classes = int(classes);
  m.features = int(features);
  m.oobError = oob;
  m.impurity.resize(features);
  for (double& v : m.impurity)
    v = r.get<double>("impurity importance");
  if (hasPerm) {
    m.permutation.resize(features);
    for (double& v : m.permutation)
      v = r.get<double>("permutation importance");
  }
  m.trees.resize(trees);
  for (uint32_t t = 0; t < trees; ++t) {
    const uint32_t count = r.get<uint32_t>("node count");
    if (count < 1 || size_t(count) > r.remaining() / 12)
      throw InputError(source, "tree " + std::to_string(t) + ": node count " +
                                   std::to_string(count) + " does not fit the file");
    std::vector<Node>& nodes = m.trees[t].nodes;
    nodes.resize(count);
    for (uint32_t i = 0; i < count; ++i) {
      Node& nd = nodes[i];
      nd.threshold = r.get<float>("threshold");
      nd.feature = r.get<uint16_t>("feature");
      nd.bin = r.get<uint8_t>("bin");
      nd.reserved = r.get<uint8_t>("reserved");
      nd.left = r.get<int32_t>("child");
      const std::string where = "tree " + std::to_string(t) + ", node " + std::to_string(i);
      if (nd.feature == kLeaf) {
        if (nd.left < 0 || uint32_t(nd.left) >= classes)
          throw InputError(source,
                           where + ": leaf class " + std::to_string(nd.left) + " out of range");
      } else {
        if (nd.feature >= features)
          throw InputError(source,
                           where + ": feature " + std::to_string(nd.feature) + " out of range");
        // Children come after their parent, so a valid file cannot loop.
        if (nd.left <= int32_t(i) || int64_t(nd.left) + 1 >= int64_t(count))
          throw InputError(source,
                           where + ": child index " + std::to_string(nd.left) + " out of range");
        if (!std::isfinite(nd.threshold))
          throw InputError(source, where + ": threshold is not finite");
      }
    }
  }
  if (r.remaining() != 0)
    throw InputError(source, std::to_string(r.remaining()) + " unexpected bytes after the trees");
  return forest;
}

}  // namespace ta
