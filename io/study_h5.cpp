#include "io/study_h5.hpp"

#include <hdf5.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <stdexcept>
#include <vector>

#include "core/error.hpp"
#include "core/study_edit.hpp"
#include "io/atomic_file.hpp"
#include "io/h5_common.hpp"

namespace ta::io {
namespace {

using h5::hdf5Message;
using h5::hdf5Mutex;
using h5::Id;
using h5::silenceHdf5;

// ---------------------------------------------------------------------------------------------
// Writing. Failures here are I/O failures (disk full, permissions): std::runtime_error.

struct Writer {
  std::string path;  // the final path, for messages
  int compression = 0;
  const RecordingInfo* recording = nullptr;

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
  // A trimmed trial is stored as recorded, its kept range beside it (docs/formats.md#trims).
  std::vector<int64_t> trimStart(N), trimEnd(N);
  std::vector<std::string> notes(N);
  std::map<const Trial*, std::pair<SignalMatrix, SignalMatrix>> recorded;
  bool anyTrim = false, anyNote = false;
  for (size_t i = 0; i < N; ++i) {
    const Trial& t = study.trials[i];
    offset[i] = int64_t(rows);
    length[i] = recordedSamples(t);
    rows += hsize_t(length[i]);
    trimStart[i] = trimFirst(t);
    trimEnd[i] = trimStart[i] + t.samples();
    notes[i] = t.note;
    anyNote = anyNote || !t.note.empty();
    if (isTrimmed(t)) {
      anyTrim = true;
      recorded[&t] = {recordedPressure(t), recordedAccel(t)};
    }
    participant[i] = t.participant;
    emotion[i] = t.emotion;
    gesture[i] = t.gesture;
    rate[i] = t.sampleRate;
    ids[i] = t.id;
    for (const auto& kv : t.conditions)
      keys.insert(kv.first);
  }
  w.signal(g, "pressure", rows, C, study.trials, [&](const Trial& t) -> const SignalMatrix& {
    const auto it = recorded.find(&t);
    return it == recorded.end() ? t.pressure : it->second.first;
  });
  if (L.hasAccelerometer)
    w.signal(g, "accel", rows, 3, study.trials, [&](const Trial& t) -> const SignalMatrix& {
      const auto it = recorded.find(&t);
      return it == recorded.end() ? t.accel : it->second.second;
    });
  w.array(g, "offset", H5T_STD_I64LE, H5T_NATIVE_INT64, {N}, offset.data());
  w.array(g, "length", H5T_STD_I64LE, H5T_NATIVE_INT64, {N}, length.data());
  w.array(g, "participant", H5T_STD_I32LE, H5T_NATIVE_INT32, {N}, participant.data());
  w.array(g, "emotion", H5T_STD_I32LE, H5T_NATIVE_INT32, {N}, emotion.data());
  w.array(g, "gesture", H5T_STD_I32LE, H5T_NATIVE_INT32, {N}, gesture.data());
  w.array(g, "sample_rate", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {N}, rate.data());
  w.strings(g, "id", ids);
  if (anyTrim) {
    w.array(g, "trim_start", H5T_STD_I64LE, H5T_NATIVE_INT64, {N}, trimStart.data());
    w.array(g, "trim_end", H5T_STD_I64LE, H5T_NATIVE_INT64, {N}, trimEnd.data());
  }
  if (anyNote) w.strings(g, "note", notes);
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

// A recorded study's protocol, log and journal position (docs/formats.md#recording).
void writeRecording(const RecordingInfo& rec, const Writer& w, hid_t file) {
  Id g = w.group(file, "recording");
  w.attrString(g, "token", rec.token);
  w.attrScalar<int64_t>(g, "journal_through", H5T_STD_I64LE, H5T_NATIVE_INT64, rec.journalThrough);
  w.strings(g, "protocol", {rec.protocol});
  w.strings(g, "events", rec.events);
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
  if (w.recording && !w.recording->empty()) writeRecording(*w.recording, w, file);
  if (H5Fflush(file, H5F_SCOPE_GLOBAL) < 0) w.fail("flush failed");
  const ssize_t size = H5Fget_file_image(file, nullptr, 0);
  if (size < 0) w.fail("cannot take the file's image");
  std::string image(size_t(size), '\0');
  if (H5Fget_file_image(file, image.data(), image.size()) != size)
    w.fail("cannot take the file's image");
  if (H5Fclose(file.release()) < 0) w.fail("close failed");
  return image;
}

}  // namespace

void saveStudy(const Study& study, const std::string& path, const SaveOptions& options) {
  validateStudy(study, "study to save as " + path);
  std::string image;
  {
    std::lock_guard lock(hdf5Mutex());
    silenceHdf5();
    image = studyFileImage(study, Writer{path, options.compression, options.recording});
  }
  writeFileAtomically(path, image);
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
