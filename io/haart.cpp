#include "io/haart.hpp"

#include <zlib.h>

#include <algorithm>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "core/error.hpp"
#include "core/thread_pool.hpp"
#include "io/atomic_file.hpp"
#include "io/csv_reader.hpp"

namespace ta::io {
namespace fs = std::filesystem;

const std::vector<std::string>& haartGestures() {
  static const std::vector<std::string> names = {"notouch", "constant", "pat",   "rub",
                                                 "scratch", "stroke",   "tickle"};
  return names;
}
const std::vector<std::string>& haartSubstrates() {
  static const std::vector<std::string> names = {"none", "foam", "curve"};
  return names;
}
const std::vector<std::string>& haartCovers() {
  static const std::vector<std::string> names = {"none", "short", "long", "fur"};
  return names;
}

namespace {

const char* const kColumns[] = {"file",    "participant",     "substrate", "cover",
                                "gesture", "challenge_split", "n_frames"};

std::string joined(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names)
    s += (s.empty() ? "" : ", ") + n;
  return s;
}

int indexIn(const std::vector<std::string>& names, std::string_view value) {
  for (size_t i = 0; i < names.size(); ++i)
    if (equalsIgnoreCase(names[i], value)) return int(i);
  return -1;
}

// "P10" -> 10, for ordering participants numerically; non-numeric ids sort after, by name.
long participantNumber(const std::string& id) {
  size_t i = 0;
  while (i < id.size() && !std::isdigit(static_cast<unsigned char>(id[i])))
    ++i;
  if (i == id.size()) return -1;
  return std::strtol(id.c_str() + i, nullptr, 10);
}

struct HaartTrialRow {
  int line = 0;
  std::string file;  // as written
  std::string path;  // resolved against the folder
  std::string participant, substrate, cover, split;
  int gesture = -1;
  long frames = 0;
};

}  // namespace

bool isHaartFolder(const std::string& dir) {
  std::error_code ec;
  const fs::path manifest = fs::path(dir) / "manifest.csv";
  if (!fs::is_directory(dir, ec) || !fs::is_regular_file(manifest, ec)) return false;
  try {
    CsvReader reader = CsvReader::open(manifest.string());
    if (!reader.next()) return false;
    const CsvHeader header(reader);
    for (const char* c : kColumns)
      if (header.find(c) < 0) return false;
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

std::string readGzipFile(const std::string& path) {
  requireRegularFile(path, "HAART recording (.csv.gz)");
  // A recording that is not gzip data (no magic bytes 1f 8b: e.g. a plain CSV named .csv.gz) is
  // the plain text it is.
  {
    std::ifstream probe(path, std::ios::binary);
    char magic[2] = {};
    if (probe.read(magic, 2) && (magic[0] != '\x1F' || magic[1] != '\x8B'))
      return readFile(path, kMaxInputBytes, "HAART recording (.csv.gz)");
  }
  gzFile file = gzopen(path.c_str(), "rb");
  if (!file) throw InputError(path, "cannot open the file");
  gzbuffer(file, 1 << 17);
  std::string out;
  out.reserve(1 << 18);
  char buffer[1 << 16];
  for (;;) {
    const int n = gzread(file, buffer, sizeof buffer);
    if (n < 0) {
      int code = 0;
      const std::string message = gzerror(file, &code);
      gzclose(file);
      throw InputError(path, "corrupt gzip data (" + message + ")");
    }
    if (n == 0) break;
    if (out.size() + size_t(n) > kMaxInputBytes) {
      gzclose(file);
      throw InputError(path, "decompresses to more than " + std::to_string(kMaxInputBytes >> 20) +
                                 " MiB, the limit for a HAART recording");
    }
    out.append(buffer, size_t(n));
  }
  // gzread reports a stream cut short only through gzerror once it reaches the end.
  int code = Z_OK;
  const std::string message = gzerror(file, &code);
  gzclose(file);
  if (code != Z_OK && code != Z_STREAM_END)
    throw InputError(path, "corrupt gzip data (" + message + ")");
  return out;
}

SignalMatrix parseHaartFrames(std::string_view text, const std::string& source, int maxFrames) {
  constexpr int kCells = kHaartGridSize * kHaartGridSize;
  std::vector<float> values;
  values.reserve(text.size() / 4);
  size_t pos = 0;
  long line = 0;
  const auto where = [&](long ln, int column) {
    return source + ":" + std::to_string(ln) + ", column " + std::to_string(column);
  };
  while (pos < text.size()) {
    size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view row = text.substr(pos, end - pos);
    if (!row.empty() && row.back() == '\r') row.remove_suffix(1);
    ++line;
    pos = end + 1;
    if (row.empty()) {
      // Blank lines are only tolerated at the very end of the file.
      size_t rest = pos;
      while (rest < text.size() && (text[rest] == '\n' || text[rest] == '\r'))
        ++rest;
      if (rest >= text.size()) {
        --line;
        break;
      }
      throw InputError(source + ":" + std::to_string(line),
                       "blank line inside the data; expected 10 comma-separated counts");
    }
    int column = 0;
    size_t cell = 0;
    for (;;) {
      size_t comma = row.find(',', cell);
      const std::string_view field =
          row.substr(cell, comma == std::string_view::npos ? std::string_view::npos : comma - cell);
      ++column;
      if (column > kHaartGridSize) {
        const long extra = 1 + std::count(row.begin() + long(cell), row.end(), ',');
        throw InputError(source + ":" + std::to_string(line),
                         "expected 10 columns, got " + std::to_string(column - 1 + extra));
      }
      // Parse a non-negative integer by hand: this loop is the hot path of a 27 MB load.
      size_t a = 0, b = field.size();
      while (a < b && (field[a] == ' ' || field[a] == '\t'))
        ++a;
      while (b > a && (field[b - 1] == ' ' || field[b - 1] == '\t'))
        --b;
      if (a == b)
        throw InputError(where(line, column), "empty cell; expected an integer count 0..1023");
      long v = 0;
      bool negative = false;
      size_t k = a;
      if (field[k] == '-' || field[k] == '+') negative = field[k++] == '-';
      if (k == b)
        throw InputError(where(line, column), "'" + std::string(field.substr(a, b - a)) +
                                                  "' is not an integer count 0..1023");
      for (; k < b; ++k) {
        const char c = field[k];
        if (c < '0' || c > '9')
          throw InputError(where(line, column), "'" + std::string(field.substr(a, b - a)) +
                                                    "' is not an integer count 0..1023");
        if (v < 100000) v = v * 10 + (c - '0');
      }
      if (negative) v = -v;
      if (v < 0 || v > 1023)
        throw InputError(where(line, column), "value " + std::string(field.substr(a, b - a)) +
                                                  " outside the 10-bit range 0..1023");
      values.push_back(float(1023 - v));  // inverted counts: 1023 means no pressure
      if (comma == std::string_view::npos) break;
      cell = comma + 1;
    }
    if (column != kHaartGridSize)
      throw InputError(source + ":" + std::to_string(line),
                       "expected 10 columns, got " + std::to_string(column));
  }
  if (line % kHaartGridSize != 0 || values.size() % kCells != 0)
    throw InputError(source + ":" + std::to_string(line),
                     "last frame cut short: a frame is 10 lines, but the file has " +
                         std::to_string(line) + " lines (frame " +
                         std::to_string(line / kHaartGridSize + 1) + " has only " +
                         std::to_string(line % kHaartGridSize) + ")");
  long frames = long(values.size() / kCells);
  if (frames == 0) throw InputError(source, "no frames: the recording is empty");
  if (maxFrames > 0) frames = std::min<long>(frames, maxFrames);
  SignalMatrix out(frames, kCells);
  std::copy(values.begin(), values.begin() + frames * kCells, out.data());
  return out;
}

namespace {

// The manifest's rows, each checked against the folder (the recording is there) and the label sets.
std::vector<HaartTrialRow> readManifest(const fs::path& root, const std::string& manifestPath) {
  std::error_code ec;
  CsvReader reader = CsvReader::open(manifestPath, kMaxInputBytes, "HAART manifest (CSV)");
  if (!reader.next()) throw InputError(manifestPath, "empty file; expected a header row");
  const CsvHeader header(reader);
  int col[7];
  for (int i = 0; i < 7; ++i)
    col[i] = header.require(kColumns[i], reader);

  std::vector<HaartTrialRow> rows;
  while (reader.next()) {
    HaartTrialRow r;
    r.line = reader.line();
    if (reader.size() != header.size())
      throw InputError(reader.where(), "expected " + std::to_string(header.size()) +
                                           " columns like the header, got " +
                                           std::to_string(reader.size()));
    const auto cell = [&](int i) { return std::string(reader[size_t(col[i])]); };
    const auto whereCol = [&](int i) { return reader.where(size_t(col[i]), kColumns[i]); };
    r.file = cell(0);
    if (r.file.empty()) throw InputError(whereCol(0), "empty; expected the recording's path");
    r.path = (root / r.file).string();
    if (!fs::is_regular_file(r.path, ec))
      throw InputError(whereCol(0), "no such file '" + r.path + "'");
    r.participant = cell(1);
    if (r.participant.empty()) throw InputError(whereCol(1), "empty; expected e.g. P3");
    r.substrate = cell(2);
    if (indexIn(haartSubstrates(), r.substrate) < 0)
      throw InputError(whereCol(2), "unknown substrate '" + r.substrate + "'; expected one of " +
                                        joined(haartSubstrates()));
    r.cover = cell(3);
    if (indexIn(haartCovers(), r.cover) < 0)
      throw InputError(whereCol(3),
                       "unknown cover '" + r.cover + "'; expected one of " + joined(haartCovers()));
    r.gesture = indexIn(haartGestures(), cell(4));
    if (r.gesture < 0)
      throw InputError(whereCol(4), "unknown gesture '" + cell(4) + "'; expected one of " +
                                        joined(haartGestures()));
    r.split = cell(5);
    if (r.split != "train" && r.split != "test")
      throw InputError(whereCol(5), "'" + r.split + "'; expected train or test");
    const int64_t frames = parseInteger(reader[size_t(col[6])], whereCol(6));
    if (frames <= 0) throw InputError(whereCol(6), "expected a positive frame count");
    r.frames = long(frames);
    rows.push_back(std::move(r));
  }
  if (rows.empty()) throw InputError(manifestPath, "no recordings listed");
  return rows;
}

// The study without its trials: names, the 10x10 grid's layout.
Study haartStudyFrame(const fs::path& root, const std::string& dir, const HaartOptions& options) {
  Study study;
  study.name = "HAART (" + root.filename().string() + ")";
  if (root.filename().empty()) study.name = "HAART";
  study.description =
      "HAART raw 10x10 pressure grid (Cang et al., ICMI 2015; Touch Challenge '15), loaded from " +
      dir + "; pressure = 1023 - count, 54 Hz" +
      (options.maxFrames > 0 ? ", first " + std::to_string(options.maxFrames) + " frames per file"
                             : ", all frames");
  study.gestures = haartGestures();
  study.nominalSampleRate = kHaartSampleRate;
  study.emotionsOnAffectGrid = false;
  SensorLayout& layout = study.layout;
  layout.gridRows = layout.gridCols = kHaartGridSize;
  layout.hasAccelerometer = false;
  layout.pressureFullScale = 1023.0f;
  constexpr float kPitch = 0.01f;  // the true taxel pitch is not published; 1 cm is nominal
  for (int r = 0; r < kHaartGridSize; ++r)
    for (int c = 0; c < kHaartGridSize; ++c) {
      PressureChannel ch;
      ch.name = "r" + std::to_string(r + 1) + "c" + std::to_string(c + 1);
      ch.region = "grid";
      // Row 1 at the top: y decreases with the row so a y-up plot shows the grid as recorded.
      ch.position = {c * kPitch, (kHaartGridSize - 1 - r) * kPitch, 0.0f};
      layout.pressure.push_back(std::move(ch));
    }

  return study;
}

// The participants of the manifest, in the order of their numbers (P2 before P10).
std::vector<std::string> sortedParticipants(const std::vector<HaartTrialRow>& rows) {
  std::vector<std::string> ids;
  for (const auto& r : rows)
    if (std::find(ids.begin(), ids.end(), r.participant) == ids.end()) ids.push_back(r.participant);
  std::sort(ids.begin(), ids.end(), [](const std::string& a, const std::string& b) {
    const long na = participantNumber(a), nb = participantNumber(b);
    return na != nb ? na < nb : a < b;
  });
  return ids;
}

// Each row's recording read (in parallel) into its trial's pressure, checked against its frame
// count; the first row's error is the one reported.
void readRecordings(const std::vector<HaartTrialRow>& rows, const std::string& manifestPath,
                    const HaartOptions& options, Study& study) {
  study.trials.resize(rows.size());
  std::vector<std::exception_ptr> errors(rows.size());
  ThreadPool pool(options.threads);
  pool.parallelFor(int64_t(rows.size()), [&](int64_t i, int) {
    const HaartTrialRow& r = rows[size_t(i)];
    try {
      const std::string text = readGzipFile(r.path);
      Trial& t = study.trials[size_t(i)];
      t.pressure = parseHaartFrames(text, r.path, 0);
      if (t.pressure.rows() != r.frames)
        throw InputError(manifestPath + ":" + std::to_string(r.line) + ", column 7 (n_frames)",
                         "says " + std::to_string(r.frames) + " frames but " + r.path + " has " +
                             std::to_string(t.pressure.rows()));
      if (options.maxFrames > 0 && t.pressure.rows() > options.maxFrames)
        t.pressure.conservativeResize(options.maxFrames, Eigen::NoChange);
    } catch (...) {
      errors[size_t(i)] = std::current_exception();  // report the first row's error, not a race
    }
  });
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
}

// Each trial's id, participant, gesture and conditions from its row.
void labelTrials(const std::vector<HaartTrialRow>& rows, Study& study) {
  for (size_t i = 0; i < rows.size(); ++i) {
    const HaartTrialRow& r = rows[i];
    Trial& t = study.trials[i];
    std::string stem = fs::path(r.file).filename().string();
    for (const char* ext : {".gz", ".csv"})
      if (stem.size() > std::strlen(ext) && stem.ends_with(ext))
        stem.resize(stem.size() - std::strlen(ext));
    t.id = r.participant + "/" + stem;
    t.participant = study.participantIndex(r.participant);
    t.gesture = r.gesture;
    t.emotion = -1;
    t.sampleRate = kHaartSampleRate;
    t.accel = SignalMatrix(0, 3);
    t.conditions = {{"substrate", r.substrate}, {"cover", r.cover}, {"challenge_split", r.split}};
  }
}

}  // namespace

Study loadHaart(const std::string& dir, const HaartOptions& options) {
  const fs::path root(dir);
  std::error_code ec;
  if (!fs::is_directory(root, ec))
    throw InputError(dir, "not a directory (expected a HAART folder)");
  const std::string manifestPath = (root / "manifest.csv").string();
  if (!fs::is_regular_file(manifestPath, ec))
    throw InputError(manifestPath, "missing: a HAART folder has a manifest.csv");
  const std::vector<HaartTrialRow> rows = readManifest(root, manifestPath);
  Study study = haartStudyFrame(root, dir, options);
  study.participants = sortedParticipants(rows);
  readRecordings(rows, manifestPath, options, study);
  labelTrials(rows, study);
  validateStudy(study, manifestPath);
  return study;
}

}  // namespace ta::io
