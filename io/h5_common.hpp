#pragma once
// What the study file's writer and reader share: the lock around the serial HDF5 library, its
// silenced error printing, its error stack as message text, and an owning identifier.
#include <hdf5.h>

#include <algorithm>
#include <mutex>
#include <string>
#include <vector>

namespace ta::io::h5 {

// The serial HDF5 library is not thread-safe: every use in this file holds this lock.
inline std::mutex& hdf5Mutex() {
  static std::mutex m;
  return m;
}

inline void silenceHdf5() {
  static std::once_flag once;
  std::call_once(once, [] { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); });
}

// The most specific messages of HDF5's error stack (then cleared), for our own error text.
inline std::string hdf5Message() {
  std::vector<std::string> descs;
  H5Ewalk2(
      H5E_DEFAULT, H5E_WALK_DOWNWARD,
      [](unsigned, const H5E_error2_t* e, void* data) -> herr_t {
        if (e->desc && *e->desc) static_cast<std::vector<std::string>*>(data)->push_back(e->desc);
        return 0;
      },
      &descs);
  H5Eclear2(H5E_DEFAULT);
  if (descs.empty()) return "";
  std::string s = descs.back();
  if (descs.size() > 1 && descs.front() != s) s = descs.front() + ": " + s;
  std::replace(s.begin(), s.end(), '\n', ' ');  // its I/O messages embed a ctime() line end
  return " (HDF5: " + s + ")";
}

// Owns one HDF5 identifier.
class Id {
 public:
  Id() = default;
  Id(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  Id(const Id&) = delete;
  Id& operator=(const Id&) = delete;
  Id(Id&& o) noexcept : id_(o.id_), close_(o.close_) { o.id_ = -1; }
  Id& operator=(Id&& o) noexcept {
    std::swap(id_, o.id_);
    std::swap(close_, o.close_);
    return *this;
  }
  ~Id() {
    if (id_ >= 0 && close_) close_(id_);
  }
  hid_t get() const { return id_; }
  operator hid_t() const { return id_; }
  bool valid() const { return id_ >= 0; }
  hid_t release() {
    const hid_t id = id_;
    id_ = -1;
    return id;
  }

 private:
  hid_t id_ = -1;
  herr_t (*close_)(hid_t) = nullptr;
};

}  // namespace ta::io::h5
