#pragma once
// The little binary form the learners' state is stored in (inside a model bundle, which carries
// the checksum): fixed-size values in the machine's byte order (little-endian on every supported
// target), arrays with their lengths. The reader names the field it was reading in every error.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

#include "core/error.hpp"

namespace ta::bytes {

class Writer {
 public:
  template <typename T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    out_.append(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  template <typename T>
  void putArray(const T* data, size_t n) {
    put(uint64_t(n));
    if (n > 0) out_.append(reinterpret_cast<const char*>(data), n * sizeof(T));
  }
  void putString(const std::string& s) { putArray(s.data(), s.size()); }
  std::string take() { return std::move(out_); }

 private:
  std::string out_;
};

class Reader {
 public:
  Reader(const std::string& bytes, std::string source)
      : bytes_(bytes), source_(std::move(source)) {}

  template <typename T>
  T get(const char* field) {
    static_assert(std::is_trivially_copyable_v<T>);
    need(sizeof(T), field, 1);
    T v;
    std::memcpy(&v, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  // A count in [lo, hi], or InputError naming the field.
  int64_t count(const char* field, int64_t lo, int64_t hi) {
    const int64_t v = int64_t(get<uint32_t>(field));
    if (v < lo || v > hi)
      fail(field, "a count in " + std::to_string(lo) + ".." + std::to_string(hi) + ", got " +
                      std::to_string(v));
    return v;
  }
  // An array of exactly `expected` elements (or any length when expected < 0).
  template <typename T>
  std::vector<T> getArray(const char* field, int64_t expected = -1) {
    const uint64_t n = get<uint64_t>(field);
    if (expected >= 0 && n != uint64_t(expected))
      fail(field, std::to_string(expected) + " values, got " + std::to_string(n));
    need(sizeof(T), field, n);
    std::vector<T> v(static_cast<size_t>(n));
    if (n > 0) std::memcpy(v.data(), bytes_.data() + pos_, size_t(n) * sizeof(T));
    pos_ += size_t(n) * sizeof(T);
    return v;
  }
  template <typename T>
  std::vector<T> getFiniteArray(const char* field, int64_t expected) {
    std::vector<T> v = getArray<T>(field, expected);
    for (const T& x : v)
      if (!std::isfinite(x)) fail(field, "finite numbers");
    return v;
  }
  std::string getString(const char* field) {
    const std::vector<char> v = getArray<char>(field);
    return std::string(v.begin(), v.end());
  }
  void finish(const char* what) const {
    if (pos_ != bytes_.size())
      fail(what, "no bytes after its end, found " + std::to_string(bytes_.size() - pos_));
  }
  [[noreturn]] void fail(const char* field, const std::string& expected) const {
    throw InputError(source_ + ": " + field, expected);
  }

 private:
  void need(size_t size, const char* field, uint64_t n) const {
    const size_t left = bytes_.size() - pos_;
    if (n > left / size)
      fail(field, std::to_string(n) + " values of " + std::to_string(size) + " bytes at byte " +
                      std::to_string(pos_) + " (truncated: " + std::to_string(left) +
                      " bytes left)");
  }

  const std::string& bytes_;
  std::string source_;
  size_t pos_ = 0;
};

}  // namespace ta::bytes
