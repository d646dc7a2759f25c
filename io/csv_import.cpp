#include "io/csv_import.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <thread>

#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "io/csv_reader.hpp"

namespace ta::io {
namespace fs = std::filesystem;
namespace {

std::string formatNumber(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

void requireColumnCount(const CsvReader& r, const CsvHeader& h) {
  if (r.size() != h.size())
    throw InputError(r.where(), "expected " + std::to_string(h.size()) +
                                    " columns as in the header, got " + std::to_string(r.size()));
}

std::string lowerCopy(std::string_view s) {
  std::string out(s);
  for (char& c : out)
    c = char(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

// A label vocabulary being built from the labels found (deriveVocabulary), or a fixed one.
template <class Entry>
struct Vocabulary {
  std::vector<Entry> given;  // the vocabulary from the options
  bool derive = false;
  std::vector<int> usedGiven;         // derive: indices into `given` seen, in first-seen order
  std::vector<std::string> unknown;   // derive: labels outside `given`, in first-seen order
  std::map<std::string, int> lookup;  // lower-case label -> provisional id (given: >= 0)

  std::function<bool(const Entry&, std::string_view)> matches;

  // Provisional id: index into `given`, or -(1 + index into `unknown`). nullopt when unknown and
  // not deriving.
  std::optional<int> resolve(std::string_view label) {
    const std::string key = lowerCopy(label);
    if (auto it = lookup.find(key); it != lookup.end()) return it->second;
    for (size_t i = 0; i < given.size(); ++i) {
      if (matches(given[i], label)) {
        if (derive && std::find(usedGiven.begin(), usedGiven.end(), int(i)) == usedGiven.end())
          usedGiven.push_back(int(i));
        lookup[key] = int(i);
        return int(i);
      }
    }
    if (!derive) return std::nullopt;
    unknown.emplace_back(label);
    const int id = -int(unknown.size());
    lookup[key] = id;
    return id;
  }
};

// Final index of a provisional id, given the final order: known entries in vocabulary order,
// then the unknown ones in first-seen order.
struct FinalOrder {
  std::map<int, int> index;
};

template <class Entry>
FinalOrder finalOrder(Vocabulary<Entry>& v) {
  FinalOrder f;
  if (!v.derive) {
    for (size_t i = 0; i < v.given.size(); ++i)
      f.index[int(i)] = int(i);
    return f;
  }
  std::vector<int> known = v.usedGiven;
  std::sort(known.begin(), known.end());
  int next = 0;
  for (int g : known)
    f.index[g] = next++;
  for (size_t u = 0; u < v.unknown.size(); ++u)
    f.index[-int(u + 1)] = next++;
  return f;
}

std::string vocabularyHint(const std::vector<std::string>& names) {
  std::string s;
  for (size_t i = 0; i < names.size() && i < 30; ++i)
    s += (i ? ", " : "") + names[i];
  if (names.size() > 30) s += ", ...";
  return s;
}

struct ManifestRow {
  int line = 0;
  std::string id;
  int participant = -1;
  int emotion = 0;   // provisional id
  int gesture = 0;   // provisional id
  std::string file;  // resolved path
  std::map<std::string, std::string> conditions;
};

struct SurveyRow {
  int line = 0;
  int participant = -1;
  int emotion = 0;
  int gesture = 0;  // provisional: >= 0 a study gesture (provisional id), or an extra (see below)
  bool extra = false;
  int extraIndex = -1;
  uint8_t rating = 0;
};

template <class Fn>
void parallelFor(size_t count, int threads, Fn&& fn) {
  int n = threads > 0 ? threads : int(std::max(1u, std::thread::hardware_concurrency()));
  n = int(std::min<size_t>(size_t(n), count));
  std::atomic<size_t> next{0};
  auto worker = [&] {
    for (size_t i = next++; i < count; i = next++)
      fn(i);
  };
  if (n <= 1) {
    worker();
    return;
  }
  std::vector<std::thread> pool;
  for (int t = 0; t < n; ++t)
    pool.emplace_back(worker);
  for (auto& t : pool)
    t.join();
}

}  // namespace

TrialCsv readTrialCsv(const std::string& path, double tolerance) {
  CsvReader r = CsvReader::open(path, kMaxInputBytes, "trial recording (CSV)");
  if (!r.next())
    throw InputError(
        path + ":1",
        "empty trial file; expected a header row naming 'time' and the sensor columns");
  const CsvHeader header(r);
  const int timeCol = header.require("time", r);
  int acc[3];
  const char* accNames[3] = {"acc_x", "acc_y", "acc_z"};
  int accFound = 0;
  for (int k = 0; k < 3; ++k)
    accFound += (acc[k] = header.find(accNames[k])) >= 0;
  if (accFound != 0 && accFound != 3)
    for (int k = 0; k < 3; ++k)
      if (acc[k] < 0)
        throw InputError(path + ":1", std::string("missing header column '") + accNames[k] +
                                          "': an accelerometer needs acc_x, acc_y and acc_z");

  TrialCsv t;
  t.hasAccelerometer = accFound == 3;
  // Column -> destination: -1 time, -2..-4 accel x..z, >= 0 pressure channel.
  std::vector<int> dest(header.size());
  std::set<std::string> seen;
  for (size_t c = 0; c < header.size(); ++c) {
    const std::string& name = header.names()[c];
    if (name.empty())
      throw InputError(r.where(c),
                       "empty column name; expected 'time', a channel name or acc_x/y/z");
    if (!seen.insert(lowerCopy(name)).second)
      throw InputError(r.where(c), "duplicate column name '" + name + "'");
    if (int(c) == timeCol) {
      dest[c] = -1;
    } else if (t.hasAccelerometer && (int(c) == acc[0] || int(c) == acc[1] || int(c) == acc[2])) {
      dest[c] = int(c) == acc[0] ? -2 : int(c) == acc[1] ? -3 : -4;
    } else {
      dest[c] = int(t.pressureChannels.size());
      t.pressureChannels.push_back(name);
    }
  }
  if (t.pressureChannels.empty())
    throw InputError(path + ":1",
                     "no pressure channel columns; expected 'time' and at least one sensor column");

  const size_t channels = t.pressureChannels.size();
  std::vector<float> pressure, accel;
  std::vector<double> time;
  std::vector<int> lines;
  while (r.next()) {
    requireColumnCount(r, header);
    const size_t row = time.size();
    pressure.resize((row + 1) * channels);
    if (t.hasAccelerometer) accel.resize((row + 1) * 3);
    float* p = pressure.data() + row * channels;
    float* a = t.hasAccelerometer ? accel.data() + row * 3 : nullptr;
    double tm = 0;
    for (size_t c = 0; c < dest.size(); ++c) {
      const int d = dest[c];
      if (d == -1) {
        tm = parseDouble(r[c], r.where(c, header.names()[c]));
        continue;
      }
      float v;
      if (!tryParseFloat(r[c], v)) v = parseFloat(r[c], r.where(c, header.names()[c]));  // throws
      if (!(std::abs(v) <= kMaxSampleMagnitude))
        throw InputError(r.where(c, header.names()[c]), sampleProblem(v));
      if (d >= 0)
        p[d] = v;
      else
        a[-2 - d] = v;
    }
    if (!time.empty() && !(tm > time.back()))
      throw InputError(r.where(size_t(timeCol), "time"),
                       "time " + formatNumber(tm) + " s does not increase (previous " +
                           formatNumber(time.back()) + " s); expected strictly increasing times");
    time.push_back(tm);
    lines.push_back(r.line());
  }
  const size_t samples = time.size();
  if (samples == 0) throw InputError(path + ":2", "empty trial: no samples after the header");
  if (samples == 1)
    throw InputError(
        path + ":" + std::to_string(lines[0]),
        "a single sample: at least 2 are needed to derive the sample rate from 'time'");

  // Each step is compared with the median step, so the message points at the irregular one.
  const double meanStep = (time.back() - time.front()) / double(samples - 1);
  if (!(meanStep > 0) || !std::isfinite(meanStep))
    throw InputError(path, "non-positive sample rate derived from the time column");
  std::vector<double> steps(samples - 1);
  for (size_t i = 1; i < samples; ++i)
    steps[i - 1] = time[i] - time[i - 1];
  std::vector<double> sorted = steps;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const double medianStep = sorted[sorted.size() / 2];
  for (size_t i = 1; i < samples; ++i) {
    const double step = steps[i - 1];
    if (std::abs(step - medianStep) > tolerance * medianStep)
      throw InputError(path + ":" + std::to_string(lines[i]) + ", column " +
                           std::to_string(timeCol + 1) + " (time)",
                       "inconsistent sample rate: time step " + formatNumber(step) +
                           " s differs from the typical step " + formatNumber(medianStep) +
                           " s by more than " + formatNumber(tolerance * 100) +
                           "%; expected uniform sampling");
  }
  t.sampleRate = 1.0 / meanStep;
  t.pressure =
      Eigen::Map<SignalMatrix>(pressure.data(), Eigen::Index(samples), Eigen::Index(channels));
  if (t.hasAccelerometer)
    t.accel = Eigen::Map<SignalMatrix>(accel.data(), Eigen::Index(samples), 3);
  else
    t.accel.resize(0, 3);
  return t;
}

void assignDefaultPositions(SensorLayout& layout) {
  const int n = layout.channelCount();
  const int cols = std::max(1, int(std::ceil(std::sqrt(double(n)))));
  for (int i = 0; i < n; ++i) {
    PressureChannel& ch = layout.pressure[size_t(i)];
    ch.region = "unknown";
    ch.position = Eigen::Vector3f(0.01f * float(i % cols), 0.01f * float(i / cols), 0.0f);
  }
}

void readLayoutCsv(const std::string& path, SensorLayout& layout) {
  CsvReader r = CsvReader::open(path, kMaxTableBytes, "layout (CSV)");
  if (!r.next())
    throw InputError(path + ":1", "empty layout file; expected a header 'channel,region,x,y,z'");
  const CsvHeader h(r);
  const int cChannel = h.require("channel", r), cRegion = h.require("region", r),
            cx = h.require("x", r), cy = h.require("y", r), cz = h.find("z");
  std::map<std::string, size_t> byName;
  for (size_t i = 0; i < layout.pressure.size(); ++i)
    byName[lowerCopy(layout.pressure[i].name)] = i;
  std::map<size_t, int> lineOf;
  while (r.next()) {
    requireColumnCount(r, h);
    const std::string_view name = r[size_t(cChannel)];
    auto it = byName.find(lowerCopy(name));
    if (it == byName.end())
      throw InputError(
          r.where(size_t(cChannel), "channel"),
          "channel '" + std::string(name) + "' is not a pressure column of the trial files");
    if (auto [prev, fresh] = lineOf.emplace(it->second, r.line()); !fresh)
      throw InputError(r.where(size_t(cChannel), "channel"),
                       "duplicate channel '" + std::string(name) + "' (also on line " +
                           std::to_string(prev->second) + ")");
    PressureChannel& ch = layout.pressure[it->second];
    ch.region = std::string(r[size_t(cRegion)]);
    ch.position.x() = parseFloat(r[size_t(cx)], r.where(size_t(cx), "x"));
    ch.position.y() = parseFloat(r[size_t(cy)], r.where(size_t(cy), "y"));
    ch.position.z() = cz >= 0 ? parseFloat(r[size_t(cz)], r.where(size_t(cz), "z")) : 0.0f;
  }
  for (size_t i = 0; i < layout.pressure.size(); ++i)
    if (!lineOf.count(i))
      throw InputError(path, "no row for channel '" + layout.pressure[i].name +
                                 "'; expected one row per pressure channel");
}

namespace {

// The state one import builds up step by step: the vocabularies as the labels are read, the
// participants in first-seen order (manifest, then survey) and the study itself.
class ManifestImport {
 public:
  ManifestImport(const std::string& manifestPath, const ImportOptions& options)
      : manifestPath_(manifestPath), options_(options) {
    emotions_.given = options.emotions;
    emotions_.derive = options.deriveVocabulary;
    emotions_.matches = [](const Emotion& e, std::string_view l) {
      return equalsIgnoreCase(e.name, l) || equalsIgnoreCase(e.code, l);
    };
    gestures_.given = options.gestures;
    gestures_.derive = options.deriveVocabulary;
    gestures_.matches = [](const std::string& g, std::string_view l) {
      return equalsIgnoreCase(g, l);
    };
    for (const Emotion& e : options.emotions)
      emotionNames_.push_back(e.name + " (" + e.code + ")");
    gestureNames_ = options.gestures;
  }

  Study run() {
    std::vector<ManifestRow> rows = readManifest();
    std::vector<TrialCsv> parsed = parseTrialFiles(rows);
    adoptFirstTrialChannels(parsed, rows);
    if (options_.layoutPath)
      readLayoutCsv(*options_.layoutPath, study_.layout);
    else
      assignDefaultPositions(study_.layout);
    const std::vector<SurveyRow> surveyRows = readSurvey();
    const FinalOrder eOrder = finalOrder(emotions_);
    const FinalOrder gOrder = finalOrder(gestures_);
    setFinalVocabularies(eOrder, gOrder);
    assembleTrials(rows, parsed, eOrder, gOrder);
    if (options_.surveyPath) fillSurvey(surveyRows, eOrder, gOrder);
    describeStudy();
    validateStudy(study_, manifestPath_);
    return std::move(study_);
  }

 private:
  // The vocabulary index of a row's label in `column` ("emotion" or "gesture").
  template <typename Entry>
  static int resolveLabel(const CsvReader& r, int column, const std::string& what,
                          Vocabulary<Entry>& vocabulary, const std::vector<std::string>& names) {
    const std::string_view label = r[size_t(column)];
    const auto index = label.empty() ? std::nullopt : vocabulary.resolve(label);
    if (!index)
      throw InputError(r.where(size_t(column), what),
                       "unknown " + what + " '" + std::string(label) +
                           "'; expected one of: " + vocabularyHint(names) +
                           " (or import with the vocabulary derived from the labels)");
    return *index;
  }

  int participantIndex(const std::string& participant) {
    auto [pit, fresh] = participantIndex_.emplace(participant, int(study_.participants.size()));
    if (fresh) study_.participants.push_back(participant);
    return pit->second;
  }

  // The manifest: one row per trial, its labels resolved and its file found.
  std::vector<ManifestRow> readManifest() {
    CsvReader r = CsvReader::open(manifestPath_, kMaxInputBytes, "manifest (CSV)");
    if (!r.next())
      throw InputError(
          manifestPath_ + ":1",
          "empty manifest; expected a header 'trial_id,participant,emotion,gesture,file'");
    const CsvHeader h(r);
    const int cId = h.require("trial_id", r), cParticipant = h.require("participant", r),
              cEmotion = h.require("emotion", r), cGesture = h.require("gesture", r),
              cFile = h.require("file", r);
    std::vector<int> conditionCols;
    for (size_t c = 0; c < h.size(); ++c)
      if (int(c) != cId && int(c) != cParticipant && int(c) != cEmotion && int(c) != cGesture &&
          int(c) != cFile) {
        if (h.names()[c].empty()) throw InputError(r.where(c), "empty column name");
        conditionCols.push_back(int(c));
      }

    const fs::path baseDir = fs::path(manifestPath_).parent_path();
    std::map<std::string, int> idLine;
    std::vector<ManifestRow> rows;
    while (r.next()) {
      requireColumnCount(r, h);
      ManifestRow row;
      row.line = r.line();
      row.id = std::string(r[size_t(cId)]);
      if (row.id.empty()) throw InputError(r.where(size_t(cId), "trial_id"), "empty trial id");
      if (auto [it, fresh] = idLine.emplace(row.id, row.line); !fresh)
        throw InputError(r.where(size_t(cId), "trial_id"),
                         "duplicate trial id '" + row.id + "' (first on line " +
                             std::to_string(it->second) + "); expected unique ids");
      const std::string participant(r[size_t(cParticipant)]);
      if (participant.empty())
        throw InputError(r.where(size_t(cParticipant), "participant"), "empty participant id");
      row.participant = participantIndex(participant);

      row.emotion = resolveLabel(r, cEmotion, "emotion", emotions_, emotionNames_);
      row.gesture = resolveLabel(r, cGesture, "gesture", gestures_, gestureNames_);

      const std::string file(r[size_t(cFile)]);
      if (file.empty()) throw InputError(r.where(size_t(cFile), "file"), "empty trial file path");
      fs::path resolved = fs::path(file).is_absolute() ? fs::path(file) : baseDir / file;
      std::error_code ec;
      if (!fs::is_regular_file(resolved, ec))
        throw InputError(
            r.where(size_t(cFile), "file"),
            "trial file '" + file + "' not found (looked for " + resolved.string() + ")");
      row.file = resolved.string();
      for (int c : conditionCols)
        if (!r[size_t(c)].empty()) row.conditions[h.names()[size_t(c)]] = std::string(r[size_t(c)]);
      rows.push_back(std::move(row));
    }
    if (rows.empty()) throw InputError(manifestPath_ + ":2", "the manifest lists no trials");
    return rows;
  }

  // Parse the trial files in parallel; report the error of the earliest manifest row.
  std::vector<TrialCsv> parseTrialFiles(const std::vector<ManifestRow>& rows) const {
    std::vector<TrialCsv> parsed(rows.size());
    std::vector<std::exception_ptr> errors(rows.size());
    parallelFor(rows.size(), options_.threads, [&](size_t i) {
      try {
        parsed[i] = readTrialCsv(rows[i].file, options_.sampleRateTolerance);
      } catch (...) {
        errors[i] = std::current_exception();
      }
    });
    for (auto& e : errors)
      if (e) std::rethrow_exception(e);
    return parsed;
  }

  // Every trial must have the first trial's channel set (any column order) and accelerometer.
  void adoptFirstTrialChannels(std::vector<TrialCsv>& parsed,
                               const std::vector<ManifestRow>& rows) {
    const TrialCsv& first = parsed[0];
    std::map<std::string, int> channelIndex;
    for (size_t c = 0; c < first.pressureChannels.size(); ++c)
      channelIndex[lowerCopy(first.pressureChannels[c])] = int(c);
    for (const std::string& name : first.pressureChannels)
      study_.layout.pressure.push_back(PressureChannel{name, "", Eigen::Vector3f::Zero()});
    study_.layout.hasAccelerometer = first.hasAccelerometer;
    for (size_t i = 1; i < parsed.size(); ++i) {
      TrialCsv& t = parsed[i];
      const std::string where = rows[i].file + ":1";
      if (t.hasAccelerometer != first.hasAccelerometer)
        throw InputError(where,
                         std::string(t.hasAccelerometer ? "has" : "lacks") +
                             " accelerometer columns acc_x,acc_y,acc_z, unlike the first trial " +
                             rows[0].file);
      std::vector<int> perm(t.pressureChannels.size());
      bool same = t.pressureChannels.size() == first.pressureChannels.size();
      for (size_t c = 0; c < t.pressureChannels.size(); ++c) {
        auto it = channelIndex.find(lowerCopy(t.pressureChannels[c]));
        if (it == channelIndex.end())
          throw InputError(where, "pressure channel '" + t.pressureChannels[c] +
                                      "' is not in the first trial " + rows[0].file +
                                      "; expected the same channels in every trial");
        perm[c] = it->second;
        same = same && perm[c] == int(c);
      }
      if (t.pressureChannels.size() != first.pressureChannels.size())
        throw InputError(where, "has " + std::to_string(t.pressureChannels.size()) +
                                    " pressure channels, the first trial " + rows[0].file +
                                    " has " + std::to_string(first.pressureChannels.size()));
      if (!same) {  // same set, other column order: reorder to the first trial's
        SignalMatrix reordered(t.pressure.rows(), t.pressure.cols());
        for (size_t c = 0; c < perm.size(); ++c)
          reordered.col(perm[c]) = t.pressure.col(Eigen::Index(c));
        t.pressure = std::move(reordered);
      }
      if (std::abs(t.sampleRate - first.sampleRate) >
          options_.sampleRateTolerance * first.sampleRate)
        throw InputError(rows[i].file, "inconsistent sample rate: " + formatNumber(t.sampleRate) +
                                           " Hz, the first trial " + rows[0].file + " has " +
                                           formatNumber(first.sampleRate) + " Hz");
    }
  }

  // Survey: its gestures are the study's, then the survey-only ones.
  std::vector<SurveyRow> readSurvey() {
    std::vector<SurveyRow> surveyRows;
    if (!options_.deriveVocabulary) extraGestures_ = options_.surveyOnlyGestures;
    if (!options_.surveyPath) return surveyRows;
    const std::string& sp = *options_.surveyPath;
    CsvReader s = CsvReader::open(sp, kMaxTableBytes, "survey (CSV)");
    if (!s.next())
      throw InputError(sp + ":1",
                       "empty survey; expected a header 'participant,emotion,gesture,rating'");
    const CsvHeader sh(s);
    const int sP = sh.require("participant", s), sE = sh.require("emotion", s),
              sG = sh.require("gesture", s), sR = sh.require("rating", s);
    std::vector<std::string> surveyGestureNames = gestureNames_;
    for (const auto& x : extraGestures_)
      surveyGestureNames.push_back(x);
    while (s.next()) {
      requireColumnCount(s, sh);
      SurveyRow row;
      row.line = s.line();
      const std::string participant(s[size_t(sP)]);
      if (participant.empty())
        throw InputError(s.where(size_t(sP), "participant"), "empty participant id");
      row.participant = participantIndex(participant);  // maybe surveyed, but no recorded trial
      const std::string_view emotion = s[size_t(sE)];
      const auto e = emotion.empty() ? std::nullopt : emotions_.resolve(emotion);
      if (!e)
        throw InputError(s.where(size_t(sE), "emotion"),
                         "unknown emotion '" + std::string(emotion) +
                             "'; expected one of: " + vocabularyHint(emotionNames_));
      row.emotion = *e;
      const std::string_view gesture = s[size_t(sG)];
      const std::optional<int> g = gesture.empty() ? std::nullopt : surveyGesture(gesture, row);
      if (!g)
        throw InputError(s.where(size_t(sG), "gesture"),
                         "unknown gesture '" + std::string(gesture) +
                             "'; expected one of: " + vocabularyHint(surveyGestureNames));
      row.gesture = *g;
      const std::string where = s.where(size_t(sR), "rating");
      const int64_t rating = parseInteger(s[size_t(sR)], where);
      if (rating < 1 || rating > 5)
        throw InputError(where, "rating " + std::to_string(rating) + " outside 1..5");
      row.rating = uint8_t(rating);
      surveyRows.push_back(row);
    }
    return surveyRows;
  }

  // A rated gesture: survey-only ones first (so deriving does not add them to the recorded
  // classes), then the study's.
  std::optional<int> surveyGesture(std::string_view gesture, SurveyRow& row) {
    for (size_t x = 0; x < extraGestures_.size(); ++x)
      if (equalsIgnoreCase(extraGestures_[x], gesture)) {
        row.extra = true;
        row.extraIndex = int(x);
        return 0;
      }
    if (options_.deriveVocabulary && !gestures_.lookup.count(lowerCopy(gesture))) {
      // Only rated, never recorded: a survey-only gesture.
      extraGestures_.emplace_back(gesture);
      row.extra = true;
      row.extraIndex = int(extraGestures_.size() - 1);
      return 0;
    }
    return gestures_.resolve(gesture);
  }

  // Final vocabularies and indices.
  void setFinalVocabularies(const FinalOrder& eOrder, const FinalOrder& gOrder) {
    if (!options_.deriveVocabulary) {
      study_.emotions = options_.emotions;
      study_.gestures = options_.gestures;
    } else {
      study_.emotions.resize(eOrder.index.size());
      for (auto [id, idx] : eOrder.index) {
        if (id >= 0) {
          study_.emotions[size_t(idx)] = emotions_.given[size_t(id)];
        } else {
          const std::string& label = emotions_.unknown[size_t(-id - 1)];
          study_.emotions[size_t(idx)] = Emotion{label, label, 0, 0};
        }
      }
      study_.gestures.resize(gOrder.index.size());
      for (auto [id, idx] : gOrder.index)
        study_.gestures[size_t(idx)] =
            id >= 0 ? gestures_.given[size_t(id)] : gestures_.unknown[size_t(-id - 1)];
    }
    const std::vector<Emotion> grid = affectGridEmotions();
    study_.emotionsOnAffectGrid = study_.emotions.size() == grid.size() &&
                                  std::equal(grid.begin(), grid.end(), study_.emotions.begin(),
                                             [](const Emotion& a, const Emotion& b) {
                                               return a.name == b.name && a.code == b.code &&
                                                      a.valence == b.valence &&
                                                      a.arousal == b.arousal;
                                             });
  }

  void assembleTrials(std::vector<ManifestRow>& rows, std::vector<TrialCsv>& parsed,
                      const FinalOrder& eOrder, const FinalOrder& gOrder) {
    double rateSum = 0;
    study_.trials.resize(rows.size());
    for (size_t i = 0; i < rows.size(); ++i) {
      Trial& t = study_.trials[i];
      t.id = std::move(rows[i].id);
      t.participant = rows[i].participant;
      t.emotion = eOrder.index.at(rows[i].emotion);
      t.gesture = gOrder.index.at(rows[i].gesture);
      t.sampleRate = parsed[i].sampleRate;
      t.pressure = std::move(parsed[i].pressure);
      t.accel = std::move(parsed[i].accel);
      t.conditions = std::move(rows[i].conditions);
      rateSum += t.sampleRate;
    }
    study_.nominalSampleRate = rateSum / double(rows.size());
  }

  void fillSurvey(const std::vector<SurveyRow>& surveyRows, const FinalOrder& eOrder,
                  const FinalOrder& gOrder) {
    std::vector<std::string> surveyGestureList = study_.gestures;
    for (const auto& x : extraGestures_)
      surveyGestureList.push_back(x);
    const size_t recorded = study_.gestures.size();
    study_.survey.resize(int(study_.participants.size()), int(study_.emotions.size()),
                         surveyGestureList);
    std::map<size_t, int> lineOf;
    for (const SurveyRow& row : surveyRows) {
      const int e = eOrder.index.at(row.emotion);
      const int g = row.extra ? int(recorded) + row.extraIndex : gOrder.index.at(row.gesture);
      const size_t cell = (size_t(row.participant) * study_.emotions.size() + size_t(e)) *
                              surveyGestureList.size() +
                          size_t(g);
      if (auto [it, fresh] = lineOf.emplace(cell, row.line); !fresh)
        throw InputError(*options_.surveyPath + ":" + std::to_string(row.line),
                         "duplicate rating for participant '" +
                             study_.participants[size_t(row.participant)] + "', emotion '" +
                             study_.emotions[size_t(e)].name + "', gesture '" +
                             surveyGestureList[size_t(g)] + "' (first on line " +
                             std::to_string(it->second) + ")");
      study_.survey.ratings[cell] = row.rating;
    }
  }

  void describeStudy() {
    study_.name = options_.name;
    if (study_.name.empty()) {
      const fs::path dir = fs::absolute(fs::path(manifestPath_)).parent_path();
      study_.name = dir.filename().string();
      if (study_.name.empty()) study_.name = fs::path(manifestPath_).stem().string();
    }
    study_.description = "imported from " + manifestPath_ + " (" +
                         std::to_string(study_.trials.size()) + " trials" +
                         (options_.surveyPath ? ", survey " + *options_.surveyPath : "") +
                         (options_.layoutPath ? ", layout " + *options_.layoutPath : "") + ")";
  }

  const std::string& manifestPath_;
  const ImportOptions& options_;
  Vocabulary<Emotion> emotions_;
  Vocabulary<std::string> gestures_;
  std::vector<std::string> emotionNames_, gestureNames_;  // the given vocabularies, for hints
  std::vector<std::string> extraGestures_;                // survey-only gestures
  std::map<std::string, int> participantIndex_;
  Study study_;
};

}  // namespace

Study importManifest(const std::string& manifestPath, const ImportOptions& options) {
  if (!(options.sampleRateTolerance >= 0))
    throw std::invalid_argument("importManifest: negative sample rate tolerance");
  return ManifestImport(manifestPath, options).run();
}

}  // namespace ta::io
