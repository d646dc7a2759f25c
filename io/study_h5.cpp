#include "io/study_h5.hpp"

#include <hdf5.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <mutex>
#include <set>
#include <stdexcept>
#include <vector>

#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "io/h5_vlen.hpp"

namespace ta::io {
namespace {

// The serial HDF5 library is not thread-safe: every use in this file holds this lock.
std::mutex& hdf5Mutex() {
  static std::mutex m;
  return m;
}

void silenceHdf5() {
  static std::once_flag once;
  std::call_once(once, [] { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); });
}

// The most specific messages of HDF5's error stack (then cleared), for our own error text.
std::string hdf5Message() {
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

// ---------------------------------------------------------------------------------------------
// Writing. Failures here are I/O failures (disk full, permissions): std::runtime_error.

struct Writer {
  std::string path;  // the final path, for messages
  int compression = 0;

  [[noreturn]] void fail(const std::string& what) const {
    throw std::runtime_error("cannot write " + path + ": " + what + hdf5Message());
  }
  hid_t check(hid_t id, const std::string& what) const {
    if (id < 0) fail(what);
    return id;
  }
  void check(herr_t status, const char* what, const std::string& name) const {
    if (status < 0) fail(std::string(what) + " " + name);
  }

  // Creation properties without object time stamps: the same study gives the same bytes.
  static Id untimed(hid_t propertyClass) {
    Id p(H5Pcreate(propertyClass), H5Pclose);
    H5Pset_obj_track_times(p, 0);
    return p;
  }

  Id group(hid_t loc, const std::string& name) const {
    Id gcpl = untimed(H5P_GROUP_CREATE);
    return Id(check(H5Gcreate2(loc, name.c_str(), H5P_DEFAULT, gcpl, H5P_DEFAULT),
                    "cannot create group " + name),
              H5Gclose);
  }

  // Fixed-length, NUL-padded UTF-8 strings, as long as the longest value (at least 1 byte):
  // reading them never involves the global heap (see io/h5_vlen.hpp for why that matters).
  static Id stringType(size_t length) {
    Id t(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(t, std::max<size_t>(length, 1));
    H5Tset_strpad(t, H5T_STR_NULLPAD);
    H5Tset_cset(t, H5T_CSET_UTF8);
    return t;
  }

  void attrString(hid_t loc, const char* name, const std::string& value) const {
    Id type = stringType(value.size());
    Id space(H5Screate(H5S_SCALAR), H5Sclose);
    Id a(check(H5Acreate2(loc, name, type, space, H5P_DEFAULT, H5P_DEFAULT),
               std::string("cannot create attribute ") + name),
         H5Aclose);
    std::vector<char> buf(H5Tget_size(type), 0);
    std::copy(value.begin(), value.end(), buf.begin());
    check(H5Awrite(a, type, buf.data()), "cannot write attribute", name);
  }

  template <class T>
  void attrScalar(hid_t loc, const char* name, hid_t fileType, hid_t memType, T value) const {
    Id space(H5Screate(H5S_SCALAR), H5Sclose);
    Id a(check(H5Acreate2(loc, name, fileType, space, H5P_DEFAULT, H5P_DEFAULT),
               std::string("cannot create attribute ") + name),
         H5Aclose);
    check(H5Awrite(a, memType, &value), "cannot write attribute", name);
  }

  void strings(hid_t loc, const std::string& name, const std::vector<std::string>& values,
               std::vector<hsize_t> dims = {}) const {
    if (dims.empty()) dims = {hsize_t(values.size())};
    size_t longest = 0;
    for (const std::string& v : values)
      longest = std::max(longest, v.size());
    Id type = stringType(longest);
    const size_t width = H5Tget_size(type);
    Id space(H5Screate_simple(int(dims.size()), dims.data(), nullptr), H5Sclose);
    Id dcpl = untimed(H5P_DATASET_CREATE);
    Id d(check(H5Dcreate2(loc, name.c_str(), type, space, H5P_DEFAULT, dcpl, H5P_DEFAULT),
               "cannot create dataset " + name),
         H5Dclose);
    if (values.empty()) return;
    std::vector<char> buf(values.size() * width, 0);
    for (size_t i = 0; i < values.size(); ++i)
      std::copy(values[i].begin(), values[i].end(), buf.begin() + std::ptrdiff_t(i * width));
    check(H5Dwrite(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()), "cannot write", name);
  }

  template <class T>
  void array(hid_t loc, const std::string& name, hid_t fileType, hid_t memType,
             const std::vector<hsize_t>& dims, const T* data) const {
    Id space(H5Screate_simple(int(dims.size()), dims.data(), nullptr), H5Sclose);
    Id dcpl = untimed(H5P_DATASET_CREATE);
    Id d(check(H5Dcreate2(loc, name.c_str(), fileType, space, H5P_DEFAULT, dcpl, H5P_DEFAULT),
               "cannot create dataset " + name),
         H5Dclose);
    hsize_t n = 1;
    for (hsize_t x : dims)
      n *= x;
    if (n > 0)
      check(H5Dwrite(d, memType, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), "cannot write", name);
  }

  // One concatenated rows x cols float32 dataset, written trial by trial.
  template <class GetMatrix>
  void signal(hid_t loc, const std::string& name, hsize_t rows, hsize_t cols,
              const std::vector<Trial>& trials, GetMatrix get) const {
    const hsize_t dims[2] = {rows, cols};
    Id space(H5Screate_simple(2, dims, nullptr), H5Sclose);
    Id dcpl = untimed(H5P_DATASET_CREATE);
    // Uncompressed: contiguous, so each trial is one direct read into its matrix (no chunk
    // cache copy). Compressed: chunks of about 1 MiB.
    if (compression > 0 && rows > 0 && cols > 0) {
      const hsize_t chunkRows = std::clamp<hsize_t>((1u << 20) / (cols * 4), 1, rows);
      const hsize_t chunk[2] = {chunkRows, cols};
      H5Pset_chunk(dcpl, 2, chunk);
      H5Pset_shuffle(dcpl);
      H5Pset_deflate(dcpl, unsigned(std::min(compression, 9)));
    }
    Id dapl(H5Pcreate(H5P_DATASET_ACCESS), H5Pclose);
    H5Pset_chunk_cache(dapl, 12421, 32u << 20, 1.0);
    Id d(check(H5Dcreate2(loc, name.c_str(), H5T_IEEE_F32LE, space, H5P_DEFAULT, dcpl, dapl),
               "cannot create dataset " + name),
         H5Dclose);
    hsize_t offset = 0;
    for (const Trial& t : trials) {
      const SignalMatrix& m = get(t);
      const hsize_t n = hsize_t(m.rows());
      if (n == 0) continue;
      const hsize_t start[2] = {offset, 0}, count[2] = {n, cols};
      Id fileSpace(H5Dget_space(d), H5Sclose);
      H5Sselect_hyperslab(fileSpace, H5S_SELECT_SET, start, nullptr, count, nullptr);
      Id memSpace(H5Screate_simple(2, count, nullptr), H5Sclose);
      check(H5Dwrite(d, H5T_NATIVE_FLOAT, memSpace, fileSpace, H5P_DEFAULT, m.data()),
            "cannot write", name);
      offset += n;
    }
  }
};

void writeRootAttributes(const Study& study, const Writer& w, hid_t file) {
  w.attrString(file, "format", kStudyFormatName);
  w.attrScalar<int32_t>(file, "version", H5T_STD_I32LE, H5T_NATIVE_INT32, kStudyFormatVersion);
  w.attrString(file, "name", study.name);
  w.attrString(file, "description", study.description);
  w.attrString(file, "created_by", std::string("touchaffect ") + TOUCHAFFECT_VERSION);
  w.attrScalar<double>(file, "nominal_sample_rate", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE,
                       study.nominalSampleRate);
}

void writeLayout(const Study& study, const Writer& w, hid_t file) {
  const SensorLayout& L = study.layout;
  const hsize_t C = hsize_t(L.channelCount());
  Id g = w.group(file, "layout");
  std::vector<std::string> names, regions;
  std::vector<float> pos;
  for (const PressureChannel& ch : L.pressure) {
    names.push_back(ch.name);
    regions.push_back(ch.region);
    pos.insert(pos.end(), {ch.position.x(), ch.position.y(), ch.position.z()});
  }
  w.strings(g, "channel_names", names);
  w.strings(g, "regions", regions);
  w.array(g, "positions", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, {C, 3}, pos.data());
  w.attrScalar<int32_t>(g, "has_accelerometer", H5T_STD_I32LE, H5T_NATIVE_INT32,
                        L.hasAccelerometer ? 1 : 0);
  w.attrScalar<int32_t>(g, "grid_rows", H5T_STD_I32LE, H5T_NATIVE_INT32, L.gridRows);
  w.attrScalar<int32_t>(g, "grid_cols", H5T_STD_I32LE, H5T_NATIVE_INT32, L.gridCols);
  w.attrScalar<float>(g, "pressure_full_scale", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT,
                      L.pressureFullScale);
}

void writeVocabularies(const Study& study, const Writer& w, hid_t file) {
  Id vocab = w.group(file, "vocab");
  Id g = w.group(vocab, "emotions");
  std::vector<std::string> names, codes;
  std::vector<int32_t> valence, arousal;
  for (const Emotion& e : study.emotions) {
    names.push_back(e.name);
    codes.push_back(e.code);
    valence.push_back(e.valence);
    arousal.push_back(e.arousal);
  }
  const hsize_t E = hsize_t(study.emotions.size());
  w.strings(g, "names", names);
  w.strings(g, "codes", codes);
  w.array(g, "valence", H5T_STD_I32LE, H5T_NATIVE_INT32, {E}, valence.data());
  w.array(g, "arousal", H5T_STD_I32LE, H5T_NATIVE_INT32, {E}, arousal.data());
  w.attrScalar<int32_t>(g, "on_affect_grid", H5T_STD_I32LE, H5T_NATIVE_INT32,
                        study.emotionsOnAffectGrid ? 1 : 0);
  w.strings(vocab, "gestures", study.gestures);
}

// The trials' signals, one row per sample, each trial a run of rows (offset, length); their
// labels and conditions.
void writeTrials(const Study& study, const Writer& w, hid_t file) {
  const SensorLayout& L = study.layout;
  const hsize_t C = hsize_t(L.channelCount());
  Id g = w.group(file, "trials");
  const size_t N = study.trials.size();
  std::vector<int64_t> offset(N), length(N);
  std::vector<int32_t> participant(N), emotion(N), gesture(N);
  std::vector<double> rate(N);
  std::vector<std::string> ids(N);
  std::set<std::string> keys;
  hsize_t rows = 0;
  for (size_t i = 0; i < N; ++i) {
    const Trial& t = study.trials[i];
    offset[i] = int64_t(rows);
    length[i] = t.samples();
    rows += hsize_t(t.samples());
    participant[i] = t.participant;
    emotion[i] = t.emotion;
    gesture[i] = t.gesture;
    rate[i] = t.sampleRate;
    ids[i] = t.id;
    for (const auto& kv : t.conditions)
      keys.insert(kv.first);
  }
  w.signal(g, "pressure", rows, C, study.trials,
           [](const Trial& t) -> const SignalMatrix& { return t.pressure; });
  if (L.hasAccelerometer)
    w.signal(g, "accel", rows, 3, study.trials,
             [](const Trial& t) -> const SignalMatrix& { return t.accel; });
  w.array(g, "offset", H5T_STD_I64LE, H5T_NATIVE_INT64, {N}, offset.data());
  w.array(g, "length", H5T_STD_I64LE, H5T_NATIVE_INT64, {N}, length.data());
  w.array(g, "participant", H5T_STD_I32LE, H5T_NATIVE_INT32, {N}, participant.data());
  w.array(g, "emotion", H5T_STD_I32LE, H5T_NATIVE_INT32, {N}, emotion.data());
  w.array(g, "gesture", H5T_STD_I32LE, H5T_NATIVE_INT32, {N}, gesture.data());
  w.array(g, "sample_rate", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {N}, rate.data());
  w.strings(g, "id", ids);
  if (!keys.empty()) {
    const std::vector<std::string> names(keys.begin(), keys.end());
    const size_t K = names.size();
    std::vector<std::string> values(N * K);
    std::vector<uint8_t> present(N * K, 0);
    for (size_t i = 0; i < N; ++i)
      for (size_t k = 0; k < K; ++k)
        if (auto it = study.trials[i].conditions.find(names[k]);
            it != study.trials[i].conditions.end()) {
          values[i * K + k] = it->second;
          present[i * K + k] = 1;
        }
    w.strings(g, "condition_names", names);
    w.strings(g, "condition_values", values, {N, K});
    w.array(g, "condition_present", H5T_STD_U8LE, H5T_NATIVE_UINT8, {N, K}, present.data());
  }
}

void writeSurvey(const Study& study, const Writer& w, hid_t file) {
  const Survey& s = study.survey;
  if (!s.ratings.empty() || !s.gestures.empty()) {
    Id g = w.group(file, "survey");
    w.array(g, "ratings", H5T_STD_U8LE, H5T_NATIVE_UINT8,
            {hsize_t(s.participants), hsize_t(s.emotions), hsize_t(s.gestures.size())},
            s.ratings.data());
    w.strings(g, "gestures", s.gestures);
  }
}

// The bytes of the study's HDF5 file. HDF5 builds the file in memory (its core driver, no
// backing store) and never touches the disk: the bytes go through writeFileAtomically like every
// other file, so a full disk, a device or a FIFO is handled in one place, and a failed write never
// leaves an HDF5 file open (which crashed the library's shutdown at exit).
std::string studyFileImage(const Study& study, const Writer& w) {
  // One allocation of about the final size (the signals dominate) instead of repeated growth.
  size_t signalBytes = 0;
  for (const Trial& t : study.trials)
    signalBytes += size_t(t.pressure.size() + t.accel.size()) * sizeof(float);
  const size_t increment = std::max<size_t>(size_t(1) << 20, signalBytes + (size_t(1) << 20));
  static std::atomic<unsigned> images{0};
  const std::string name = "touchaffect-study-image-" + std::to_string(images++);
  Id fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  H5Pset_fapl_core(fapl, increment, 0);
  Id fcpl = Writer::untimed(H5P_FILE_CREATE);  // the root group, too, without a time stamp
  Id file(w.check(H5Fcreate(name.c_str(), H5F_ACC_TRUNC, fcpl, fapl), "cannot create the file"),
          H5Fclose);
  writeRootAttributes(study, w, file);
  writeLayout(study, w, file);
  writeVocabularies(study, w, file);
  w.strings(file, "participants", study.participants);
  writeTrials(study, w, file);
  writeSurvey(study, w, file);
  if (H5Fflush(file, H5F_SCOPE_GLOBAL) < 0) w.fail("flush failed");
  const ssize_t size = H5Fget_file_image(file, nullptr, 0);
  if (size < 0) w.fail("cannot take the file's image");
  std::string image(size_t(size), '\0');
  if (H5Fget_file_image(file, image.data(), image.size()) != size)
    w.fail("cannot take the file's image");
  if (H5Fclose(file.release()) < 0) w.fail("close failed");
  return image;
}

// ---------------------------------------------------------------------------------------------
// Reading. Everything wrong with the file is an InputError naming file:/hdf5/path.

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

Study readStudyFile(const std::string& path) {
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
  validateStudy(s, path);
  return s;
}

}  // namespace

void saveStudy(const Study& study, const std::string& path, const SaveOptions& options) {
  validateStudy(study, "study to save as " + path);
  std::string image;
  {
    std::lock_guard lock(hdf5Mutex());
    silenceHdf5();
    image = studyFileImage(study, Writer{path, options.compression});
  }
  writeFileAtomically(path, image);
}

Study loadStudy(const std::string& path) {
  std::lock_guard lock(hdf5Mutex());
  silenceHdf5();
  try {
    return readStudyFile(path);
  } catch (...) {
    H5Eclear2(H5E_DEFAULT);
    throw;
  }
}

bool looksLikeHdf5(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return false;
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  static const char kSignature[8] = {'\x89', 'H', 'D', 'F', '\r', '\n', '\x1a', '\n'};
  // The superblock may follow a user block of 512, 1024, 2048, ... bytes.
  for (std::streamoff at = 0; at <= (1 << 20); at = at == 0 ? 512 : at * 2) {
    char buf[8];
    in.clear();
    in.seekg(at);
    if (!in.read(buf, 8)) return false;
    if (std::memcmp(buf, kSignature, 8) == 0) return true;
  }
  return false;
}

}  // namespace ta::io
