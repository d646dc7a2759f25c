// Reading a study file: every size, shape and type checked before libhdf5 allocates or reads by
// it, so a damaged or foreign file is an InputError naming file:/hdf5/path, never a crash.
#include <hdf5.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <limits>
#include <mutex>
#include <optional>
#include <vector>

#include "core/error.hpp"
#include "core/study_edit.hpp"
#include "io/atomic_file.hpp"
#include "io/h5_common.hpp"
#include "io/h5_vlen.hpp"
#include "io/study_h5.hpp"
#include "io/study_journal.hpp"

namespace ta::io {
namespace {

using h5::hdf5Message;
using h5::Id;

uint64_t memoryLimitBytes() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), pageSize = ::sysconf(_SC_PAGE_SIZE);
  if (pages > 0 && pageSize > 0) return uint64_t(pages) * uint64_t(pageSize);
  return uint64_t(64) << 30;
}

// Element count of a shape, saturating instead of overflowing (damaged files declare anything).
uint64_t product(const std::vector<hsize_t>& e) {
  uint64_t n = 1;
  for (hsize_t x : e) {
    if (x == 0) return 0;
    n = n > std::numeric_limits<uint64_t>::max() / x ? std::numeric_limits<uint64_t>::max() : n * x;
  }
  return n;
}

// Bounds on element sizes read from the file, checked before libhdf5 allocates by them: numbers
// are at most 16 bytes (long double); a fixed-length string element (a name, an id, a condition
// value) at most 64 KiB.
constexpr size_t kMaxNumberBytes = 16;
constexpr size_t kMaxStringBytes = size_t(64) << 10;

struct Reader {
  std::string path;
  hid_t file = -1;
  h5::VlenStringReader* vlen = nullptr;
  uint64_t fileBytes = 0;

  std::string where(const std::string& obj) const { return path + ":" + obj; }
  [[noreturn]] void fail(const std::string& obj, const std::string& what) const {
    throw InputError(where(obj), what + hdf5Message());
  }

  bool exists(hid_t loc, const std::string& name) const {
    const htri_t r = H5Lexists(loc, name.c_str(), H5P_DEFAULT);
    H5Eclear2(H5E_DEFAULT);
    return r > 0;
  }

  Id openDataset(const std::string& name) const {
    if (!exists(file, name)) fail(name, "missing dataset; expected it in a TouchAffect study file");
    Id dapl(H5Pcreate(H5P_DATASET_ACCESS), H5Pclose);
    H5Pset_chunk_cache(dapl, 12421, 32u << 20, 1.0);
    const hid_t d = H5Dopen2(file, name.c_str(), dapl);
    if (d < 0) fail(name, "cannot open dataset");
    return Id(d, H5Dclose);
  }

  std::vector<hsize_t> dims(hid_t d, const std::string& name) const {
    Id space(H5Dget_space(d), H5Sclose);
    const int rank = space.valid() ? H5Sget_simple_extent_ndims(space) : -1;
    if (rank < 0) fail(name, "cannot read the dataset's shape");
    std::vector<hsize_t> out(static_cast<size_t>(rank));
    H5Sget_simple_extent_dims(space, out.data(), nullptr);
    return out;
  }

  std::string shape(const std::vector<hsize_t>& d) const {
    std::string s;
    for (size_t i = 0; i < d.size(); ++i)
      s += (i ? " x " : "") + std::to_string(d[i]);
    return s.empty() ? "scalar" : s;
  }

  // Checks the rank and any fixed extents (-1 = any) and returns the extents.
  std::vector<hsize_t> expectShape(hid_t d, const std::string& name,
                                   std::initializer_list<int64_t> expected) const {
    const std::vector<hsize_t> got = dims(d, name);
    bool ok = got.size() == expected.size();
    std::string want;
    size_t i = 0;
    for (int64_t e : expected) {
      want += (i ? " x " : "") + (e < 0 ? std::string("n") : std::to_string(e));
      if (ok && e >= 0 && got[i] != hsize_t(e)) ok = false;
      ++i;
    }
    if (!ok) fail(name, "shape " + shape(got) + ", expected " + want);
    return got;
  }

  // Every element of the small arrays (names, ids, indices, ratings) takes at least a byte of the
  // file: a count beyond the file's size is a damaged shape, refused before allocating by it.
  void checkCount(const std::string& name, uint64_t count) const {
    if (count > fileBytes)
      throw InputError(where(name),
                       "declares " + std::to_string(count) + " elements, more than the file's " +
                           std::to_string(fileBytes) + " bytes hold; the file is damaged");
  }

  void checkAllocation(const std::string& name, uint64_t count, uint64_t elementBytes) const {
    const uint64_t limit = memoryLimitBytes();
    if (elementBytes != 0 && count > limit / elementBytes)
      throw InputError(where(name), "declares " + std::to_string(count) + " elements (" +
                                        std::to_string(count / (1 << 20) * elementBytes) +
                                        " MiB), more than this machine's memory of " +
                                        std::to_string(limit >> 20) + " MiB; the file is damaged");
  }

  // libhdf5 1.10.8 copies a compact dataset's elements out of its object header without checking
  // that the header holds them all: a damaged size made it memcpy from a null pointer (fuzzing,
  // docs/reliability.md finding 8). Refused here, before any read. `rows` of `perRow` elements.
  void expectStoredElements(hid_t d, const std::string& name, uint64_t rows,
                            uint64_t perRow = 1) const {
    Id dcpl(H5Dget_create_plist(d), H5Pclose);
    if (!dcpl.valid()) fail(name, "cannot read the dataset's storage layout");
    if (H5Pget_layout(dcpl) != H5D_COMPACT || rows == 0) return;
    Id type(H5Dget_type(d), H5Tclose);
    const uint64_t elementBytes =
        H5Tis_variable_str(type) > 0 ? vlen->diskElementBytes(where(name)) : H5Tget_size(type);
    const uint64_t stored = H5Dget_storage_size(d);
    if (elementBytes == 0 || perRow == 0 || rows > stored / elementBytes / perRow)
      throw InputError(where(name),
                       "holds " + std::to_string(stored) + " bytes of data, too few for " +
                           std::to_string(rows) + (perRow > 1 ? " rows of " : "") +
                           (perRow > 1 ? std::to_string(perRow) : "") + " elements of " +
                           std::to_string(elementBytes) + " bytes; the file is damaged");
  }

  void expectClass(hid_t d, const std::string& name, H5T_class_t want, const char* wantName) const {
    Id type(H5Dget_type(d), H5Tclose);
    const H5T_class_t c = H5Tget_class(type);
    if (c != want) fail(name, std::string("wrong element type; expected ") + wantName);
    // libhdf5 sizes its conversion buffers by the file's element size without a bound.
    const size_t size = H5Tget_size(type);
    if ((c == H5T_INTEGER || c == H5T_FLOAT) && (size == 0 || size > kMaxNumberBytes))
      fail(name, "elements of " + std::to_string(size) + " bytes; expected a number of at most " +
                     std::to_string(kMaxNumberBytes) + " bytes (the file is damaged)");
  }

  template <class T>
  std::vector<T> numbers(const std::string& name, hid_t memType, H5T_class_t cls,
                         std::initializer_list<int64_t> shapeWanted,
                         std::vector<hsize_t>* extents = nullptr) const {
    Id d = openDataset(name);
    expectClass(d, name, cls, cls == H5T_FLOAT ? "floating point" : "integer");
    const std::vector<hsize_t> e = expectShape(d, name, shapeWanted);
    const uint64_t n = product(e);
    checkCount(name, n);
    checkAllocation(name, n, sizeof(T));
    expectStoredElements(d, name, n);
    std::vector<T> out(n);
    if (n > 0 && H5Dread(d, memType, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0)
      fail(name, "cannot read dataset");
    if (extents) *extents = e;
    return out;
  }

  std::vector<std::string> strings(const std::string& name,
                                   std::initializer_list<int64_t> shapeWanted) const {
    Id d = openDataset(name);
    expectClass(d, name, H5T_STRING, "strings");
    const std::vector<hsize_t> e = expectShape(d, name, shapeWanted);
    const uint64_t n = product(e);
    checkCount(name, n);
    checkAllocation(name, n, 64);
    std::vector<std::string> out(n);
    if (n == 0) return out;
    Id fileType(H5Dget_type(d), H5Tclose);
    // Variable-length (h5py's default, and this writer's before fixed-length strings): never
    // through libhdf5's own conversion, which trusts the global heap.
    if (H5Tis_variable_str(fileType) > 0) {
      checkAllocation(name, n, 16);
      expectStoredElements(d, name, n);
      return vlen->readDataset(d, n, where(name));
    } else {  // fixed-length strings (numpy 'S' arrays, MATLAB char)
      const size_t size = H5Tget_size(fileType);
      if (size == 0 || size > kMaxStringBytes)
        fail(name, "strings of " + std::to_string(size) + " bytes each; expected at most " +
                       std::to_string(kMaxStringBytes) + " (the file is damaged)");
      checkAllocation(name, n, size);
      expectStoredElements(d, name, n);
      Id memType(H5Tcopy(H5T_C_S1), H5Tclose);
      H5Tset_size(memType, size);
      H5Tset_cset(memType, H5Tget_cset(fileType));
      H5Tset_strpad(memType, H5T_STR_NULLPAD);
      std::vector<char> buf(n * size);
      if (H5Dread(d, memType, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()) < 0)
        fail(name, "cannot read strings");
      const bool spacePad = H5Tget_strpad(fileType) == H5T_STR_SPACEPAD;
      for (size_t i = 0; i < n; ++i) {
        std::string s(buf.data() + i * size, strnlen(buf.data() + i * size, size));
        if (spacePad) s.erase(s.find_last_not_of(' ') + 1);
        out[i] = std::move(s);
      }
    }
    return out;
  }

  Id openAttr(hid_t loc, const std::string& obj, const char* name, bool required) const {
    const htri_t r = H5Aexists(loc, name);
    H5Eclear2(H5E_DEFAULT);
    if (r <= 0) {
      if (required) fail(obj, std::string("missing attribute '") + name + "'");
      return Id();
    }
    const hid_t a = H5Aopen(loc, name, H5P_DEFAULT);
    if (a < 0) fail(obj, std::string("cannot open attribute '") + name + "'");
    return Id(a, H5Aclose);
  }

  std::optional<std::string> attrString(hid_t loc, const std::string& obj, const char* name,
                                        bool required) const {
    Id a = openAttr(loc, obj, name, required);
    if (!a.valid()) return std::nullopt;
    Id type(H5Aget_type(a), H5Tclose);
    Id space(H5Aget_space(a), H5Sclose);
    if (H5Tget_class(type) != H5T_STRING || H5Sget_simple_extent_npoints(space) != 1)
      fail(obj, std::string("attribute '") + name + "' is not a single string");
    if (H5Tis_variable_str(type) > 0)
      return vlen->readAttribute(a, 1, where(obj) + " attribute '" + name + "'").front();
    const size_t size = H5Tget_size(type);
    if (size > (1u << 24)) fail(obj, std::string("attribute '") + name + "' is implausibly long");
    std::vector<char> buf(size + 1, 0);
    Id memType(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(memType, size);
    H5Tset_cset(memType, H5Tget_cset(type));
    H5Tset_strpad(memType, H5T_STR_NULLPAD);  // all `size` bytes (NULLTERM would drop the last)
    if (H5Aread(a, memType, buf.data()) < 0)
      fail(obj, std::string("cannot read attribute '") + name + "'");
    std::string s(buf.data(), strnlen(buf.data(), size));
    if (H5Tget_strpad(type) == H5T_STR_SPACEPAD) s.erase(s.find_last_not_of(' ') + 1);
    return s;
  }

  template <class T>
  std::optional<T> attrNumber(hid_t loc, const std::string& obj, const char* name, hid_t memType,
                              bool required) const {
    Id a = openAttr(loc, obj, name, required);
    if (!a.valid()) return std::nullopt;
    Id type(H5Aget_type(a), H5Tclose);
    Id space(H5Aget_space(a), H5Sclose);
    const H5T_class_t c = H5Tget_class(type);
    if ((c != H5T_INTEGER && c != H5T_FLOAT) || H5Sget_simple_extent_npoints(space) != 1)
      fail(obj, std::string("attribute '") + name + "' is not a single number");
    if (H5Tget_size(type) == 0 || H5Tget_size(type) > kMaxNumberBytes)
      fail(obj, std::string("attribute '") + name + "' has a number of " +
                    std::to_string(H5Tget_size(type)) + " bytes (the file is damaged)");
    T v{};
    if (H5Aread(a, memType, &v) < 0) fail(obj, std::string("cannot read attribute '") + name + "'");
    return v;
  }

  Id openGroup(const std::string& name) const {
    if (!exists(file, name)) fail(name, "missing group; expected it in a TouchAffect study file");
    const hid_t g = H5Gopen2(file, name.c_str(), H5P_DEFAULT);
    if (g < 0) fail(name, "cannot open group");
    return Id(g, H5Gclose);
  }
};

// Before opening: an existing regular file that HDF5 recognises.
void requireHdf5File(const std::string& path) {
  {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) throw InputError(path, "no such file");
    if (std::filesystem::is_directory(path, ec))
      throw InputError(path, "is a directory; expected a study file (.h5)");
    requireRegularFile(path, "study file (.h5)");
  }
  const htri_t isHdf5 = H5Fis_hdf5(path.c_str());
  H5Eclear2(H5E_DEFAULT);
  if (isHdf5 <= 0)
    throw InputError(path, "not an HDF5 file; expected a TouchAffect study file (.h5)");
}

// Identify before reading anything else: foreign files and future versions get a clear message.
void checkFormat(const Reader& r) {
  const std::string& path = r.path;
  const auto format = r.attrString(r.file, "/", "format", false);
  if (!format)
    throw InputError(path + ":/", std::string("no 'format' attribute: not a TouchAffect study file "
                                              "(expected format=\"") +
                                      kStudyFormatName + "\")");
  if (*format != kStudyFormatName)
    throw InputError(path + ":/",
                     "format is '" + *format + "', expected '" + kStudyFormatName + "'");
  const auto version = r.attrNumber<int64_t>(r.file, "/", "version", H5T_NATIVE_INT64, true);
  if (*version > kStudyFormatVersion)
    throw InputError(path + ":/", "schema version " + std::to_string(*version) +
                                      " is newer than this TouchAffect reads (version " +
                                      std::to_string(kStudyFormatVersion) +
                                      "); update TouchAffect to open it");
  if (*version < 1)
    throw InputError(path + ":/",
                     "schema version " + std::to_string(*version) + " is invalid; expected 1");
}

void readLayout(const Reader& r, Study& s) {
  Id g = r.openGroup("/layout");
  const auto names = r.strings("/layout/channel_names", {-1});
  const int64_t C = int64_t(names.size());
  const auto regions = r.strings("/layout/regions", {C});
  const auto pos = r.numbers<float>("/layout/positions", H5T_NATIVE_FLOAT, H5T_FLOAT, {C, 3});
  s.layout.pressure.resize(size_t(C));
  for (size_t i = 0; i < size_t(C); ++i) {
    s.layout.pressure[i].name = names[i];
    s.layout.pressure[i].region = regions[i];
    s.layout.pressure[i].position = Eigen::Vector3f(pos[i * 3], pos[i * 3 + 1], pos[i * 3 + 2]);
  }
  s.layout.hasAccelerometer =
      r.attrNumber<int32_t>(g, "/layout", "has_accelerometer", H5T_NATIVE_INT32, true).value() != 0;
  s.layout.gridRows =
      r.attrNumber<int32_t>(g, "/layout", "grid_rows", H5T_NATIVE_INT32, false).value_or(0);
  s.layout.gridCols =
      r.attrNumber<int32_t>(g, "/layout", "grid_cols", H5T_NATIVE_INT32, false).value_or(0);
  s.layout.pressureFullScale =
      r.attrNumber<float>(g, "/layout", "pressure_full_scale", H5T_NATIVE_FLOAT, false)
          .value_or(1023.0f);
}

void readVocabulariesAndParticipants(const Reader& r, Study& s) {
  const auto names = r.strings("/vocab/emotions/names", {-1});
  const int64_t E = int64_t(names.size());
  const auto codes = r.strings("/vocab/emotions/codes", {E});
  const auto valence =
      r.numbers<int32_t>("/vocab/emotions/valence", H5T_NATIVE_INT32, H5T_INTEGER, {E});
  const auto arousal =
      r.numbers<int32_t>("/vocab/emotions/arousal", H5T_NATIVE_INT32, H5T_INTEGER, {E});
  for (size_t i = 0; i < size_t(E); ++i)
    s.emotions.push_back({names[i], codes[i], valence[i], arousal[i]});
  Id g = r.openGroup("/vocab/emotions");
  s.emotionsOnAffectGrid =
      r.attrNumber<int32_t>(g, "/vocab/emotions", "on_affect_grid", H5T_NATIVE_INT32, false)
          .value_or(0) != 0;
  s.gestures = r.strings("/vocab/gestures", {-1});
  s.participants = r.strings("/participants", {-1});
}

// The per-trial index arrays (all the same length).
struct TrialIndex {
  int64_t count = 0;
  std::vector<int64_t> offset, length;
  std::vector<int32_t> participant, emotion, gesture;
  std::vector<double> rate;
  std::vector<std::string> ids;
};

TrialIndex readTrialIndex(const Reader& r) {
  TrialIndex x;
  std::vector<hsize_t> ext;
  x.offset = r.numbers<int64_t>("/trials/offset", H5T_NATIVE_INT64, H5T_INTEGER, {-1}, &ext);
  const int64_t N = x.count = int64_t(ext[0]);
  x.length = r.numbers<int64_t>("/trials/length", H5T_NATIVE_INT64, H5T_INTEGER, {N});
  x.participant = r.numbers<int32_t>("/trials/participant", H5T_NATIVE_INT32, H5T_INTEGER, {N});
  x.emotion = r.numbers<int32_t>("/trials/emotion", H5T_NATIVE_INT32, H5T_INTEGER, {N});
  x.gesture = r.numbers<int32_t>("/trials/gesture", H5T_NATIVE_INT32, H5T_INTEGER, {N});
  x.rate = r.numbers<double>("/trials/sample_rate", H5T_NATIVE_DOUBLE, H5T_FLOAT, {N});
  x.ids = r.strings("/trials/id", {N});
  return x;
}

// Every trial spans rows inside the signal datasets, and all of them fit in memory.
void checkTrialSpans(const Reader& r, const TrialIndex& x, hsize_t rows, uint64_t rowBytes) {
  uint64_t total = 0;
  for (int64_t i = 0; i < x.count; ++i) {
    const std::string at = "/trials/length[" + std::to_string(i) + "]";
    if (x.length[size_t(i)] <= 0)
      throw InputError(r.where(at), "trial '" + x.ids[size_t(i)] + "' has length " +
                                        std::to_string(x.length[size_t(i)]) + ", expected > 0");
    if (x.offset[size_t(i)] < 0 || uint64_t(x.offset[size_t(i)]) > rows ||
        uint64_t(x.length[size_t(i)]) > rows - uint64_t(x.offset[size_t(i)]))
      throw InputError(r.where("/trials/offset[" + std::to_string(i) + "]"),
                       "trial '" + x.ids[size_t(i)] + "' spans rows " +
                           std::to_string(x.offset[size_t(i)]) + "..+" +
                           std::to_string(x.length[size_t(i)]) + ", beyond the " +
                           std::to_string(rows) + " rows of /trials/pressure");
    total += uint64_t(x.length[size_t(i)]);
  }
  r.checkAllocation("/trials/length", total, rowBytes);
}

void readTrialConditions(const Reader& r, Study& s, int64_t N) {
  const auto keys = r.strings("/trials/condition_names", {-1});
  const int64_t K = int64_t(keys.size());
  const auto values = r.strings("/trials/condition_values", {N, K});
  const auto present =
      r.numbers<uint8_t>("/trials/condition_present", H5T_NATIVE_UINT8, H5T_INTEGER, {N, K});
  for (size_t i = 0; i < size_t(N); ++i)
    for (size_t k = 0; k < size_t(K); ++k)
      if (present[i * size_t(K) + k]) s.trials[i].conditions[keys[k]] = values[i * size_t(K) + k];
}

// The kept range of each trial (docs/formats.md#trims): the rows read are the trial as recorded.
void readTrims(const Reader& r, Study& s, int64_t N) {
  const auto start = r.numbers<int64_t>("/trials/trim_start", H5T_NATIVE_INT64, H5T_INTEGER, {N});
  const auto end = r.numbers<int64_t>("/trials/trim_end", H5T_NATIVE_INT64, H5T_INTEGER, {N});
  for (size_t i = 0; i < size_t(N); ++i)
    trimTrial(s.trials[i], start[i], end[i],
              r.where("/trials/trim_start[" + std::to_string(i) + "]") + " (trial '" +
                  s.trials[i].id + "')");
}

// Trials: index arrays first (all the same length), then the signals, checked before allocating.
void readTrials(const Reader& r, Study& s) {
  const TrialIndex x = readTrialIndex(r);
  const int64_t N = x.count;

  const int64_t C = s.layout.channelCount();
  Id pressure = r.openDataset("/trials/pressure");
  r.expectClass(pressure, "/trials/pressure", H5T_FLOAT, "floating point");
  const hsize_t rows = r.expectShape(pressure, "/trials/pressure", {-1, C})[0];
  r.expectStoredElements(pressure, "/trials/pressure", rows, uint64_t(C));
  Id accel;
  if (s.layout.hasAccelerometer) {
    accel = r.openDataset("/trials/accel");
    r.expectClass(accel, "/trials/accel", H5T_FLOAT, "floating point");
    r.expectShape(accel, "/trials/accel", {int64_t(rows), 3});
    r.expectStoredElements(accel, "/trials/accel", rows, 3);
  }
  checkTrialSpans(r, x, rows, uint64_t(C + (s.layout.hasAccelerometer ? 3 : 0)) * 4);

  s.trials.resize(size_t(N));
  for (size_t i = 0; i < size_t(N); ++i) {
    Trial& t = s.trials[i];
    t.id = x.ids[i];
    t.participant = x.participant[i];
    t.emotion = x.emotion[i];
    t.gesture = x.gesture[i];
    t.sampleRate = x.rate[i];
    const hsize_t n = hsize_t(x.length[i]);
    auto readRows = [&](hid_t d, const char* name, SignalMatrix& m, hsize_t cols) {
      m.resize(Eigen::Index(n), Eigen::Index(cols));
      if (cols == 0) return;
      const hsize_t start[2] = {hsize_t(x.offset[i]), 0}, count[2] = {n, cols};
      Id fileSpace(H5Dget_space(d), H5Sclose);
      H5Sselect_hyperslab(fileSpace, H5S_SELECT_SET, start, nullptr, count, nullptr);
      Id memSpace(H5Screate_simple(2, count, nullptr), H5Sclose);
      if (H5Dread(d, H5T_NATIVE_FLOAT, memSpace, fileSpace, H5P_DEFAULT, m.data()) < 0)
        r.fail(name, "cannot read rows of trial '" + t.id + "'");
    };
    readRows(pressure, "/trials/pressure", t.pressure, hsize_t(C));
    if (s.layout.hasAccelerometer)
      readRows(accel, "/trials/accel", t.accel, 3);
    else
      t.accel.resize(0, 3);
  }
  if (r.exists(r.file, "/trials/condition_names")) readTrialConditions(r, s, N);
  if (r.exists(r.file, "/trials/trim_start")) readTrims(r, s, N);
  if (r.exists(r.file, "/trials/note")) {
    const auto notes = r.strings("/trials/note", {N});
    for (size_t i = 0; i < size_t(N); ++i)
      s.trials[i].note = notes[i];
  }
}

// Survey (optional).
void readSurvey(const Reader& r, Study& s) {
  std::vector<hsize_t> ext;
  auto ratings =
      r.numbers<uint8_t>("/survey/ratings", H5T_NATIVE_UINT8, H5T_INTEGER, {-1, -1, -1}, &ext);
  auto gestures = r.strings("/survey/gestures", {int64_t(ext[2])});
  if (ext[0] > uint64_t(std::numeric_limits<int>::max()) ||
      ext[1] > uint64_t(std::numeric_limits<int>::max()))
    throw InputError(r.where("/survey/ratings"), "implausible dimensions");
  s.survey.participants = int(ext[0]);
  s.survey.emotions = int(ext[1]);
  s.survey.gestures = std::move(gestures);
  s.survey.ratings = std::move(ratings);
  if (!s.survey.ratings.empty() && size_t(s.survey.participants) != s.participants.size())
    throw InputError(r.where("/survey/ratings"), "rates " + std::to_string(s.survey.participants) +
                                                     " participants, the study has " +
                                                     std::to_string(s.participants.size()) +
                                                     " (/participants)");
  if (!s.survey.ratings.empty() && size_t(s.survey.emotions) != s.emotions.size())
    throw InputError(r.where("/survey/ratings"),
                     "rates " + std::to_string(s.survey.emotions) + " emotions, the study has " +
                         std::to_string(s.emotions.size()) + " (/vocab/emotions)");
}

void readRecording(const Reader& r, RecordingInfo& rec) {
  Id g = r.openGroup("/recording");
  rec.token = r.attrString(g, "/recording", "token", true).value_or("");
  rec.journalThrough =
      r.attrNumber<int64_t>(g, "/recording", "journal_through", H5T_NATIVE_INT64, true).value_or(0);
  rec.protocol = r.strings("/recording/protocol", {1})[0];
  rec.events = r.strings("/recording/events", {-1});
  if (rec.token.empty()) throw InputError(r.where("/recording"), "a non-empty token");
}

Study readStudyFile(const std::string& path, RecordingInfo& rec) {
  requireHdf5File(path);
  Id fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, fapl);
  if (f < 0)
    throw InputError(path, "cannot open the HDF5 file; it is truncated or damaged" + hdf5Message());
  Id file(f, H5Fclose);
  h5::VlenStringReader vlen(file, path);
  std::error_code sizeError;
  Reader r{path, file, &vlen, std::filesystem::file_size(path, sizeError)};
  checkFormat(r);

  Study s;
  s.name = r.attrString(file, "/", "name", false).value_or("");
  s.description = r.attrString(file, "/", "description", false).value_or("");
  s.nominalSampleRate =
      r.attrNumber<double>(file, "/", "nominal_sample_rate", H5T_NATIVE_DOUBLE, false)
          .value_or(0.0);
  readLayout(r, s);
  readVocabulariesAndParticipants(r, s);
  readTrials(r, s);
  if (r.exists(file, "/survey")) readSurvey(r, s);
  if (r.exists(file, "/recording")) readRecording(r, rec);
  validateStudy(s, path);
  return s;
}

}  // namespace

Study loadStudy(const std::string& path) {
  RecordingInfo recording;
  return loadStudy(path, recording);
}

Study loadStudy(const std::string& path, RecordingInfo& recording) {
  std::lock_guard lock(h5::hdf5Mutex());
  h5::silenceHdf5();
  try {
    recording = RecordingInfo{};
    Study s = readStudyFile(path, recording);
    // A recording in progress (or killed) keeps its latest trials in the journal beside the file.
    if (!recording.empty() && foldJournal(s, recording, path)) validateStudy(s, journalPath(path));
    return s;
  } catch (...) {
    H5Eclear2(H5E_DEFAULT);
    throw;
  }
}

}  // namespace ta::io
