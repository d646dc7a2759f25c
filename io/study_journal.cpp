#include "io/study_journal.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "core/error.hpp"
#include "core/live/stream_protocol.hpp"
#include "core/progress.hpp"
#include "core/study_edit.hpp"
#include "io/atomic_file.hpp"
#include "io/study_h5.hpp"
#include "io/system_error.hpp"

namespace ta::io {
namespace {

constexpr uint8_t kRecordMagic[4] = {'T', 'A', 'J', '1'};
constexpr size_t kRecordHeaderBytes = 12;
constexpr uint32_t kMaxRecordBytes = 1u << 30;

uint32_t readU32(const uint8_t* p) {
  return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
}
void putU32(std::string& out, uint32_t v) {
  for (int i = 0; i < 4; ++i)
    out.push_back(char((v >> (8 * i)) & 0xff));
}

// One complete record: its JSON header and the float32 values after it.
struct Record {
  nlohmann::json header;
  std::vector<float> values;
};

// Splits the file into complete records; stops at the first torn or damaged one.
std::vector<Record> readRecords(const std::string& bytes, JournalScan* scan) {
  std::vector<Record> out;
  size_t at = 0;
  const auto* data = reinterpret_cast<const uint8_t*>(bytes.data());
  while (at + kRecordHeaderBytes <= bytes.size()) {
    if (std::memcmp(data + at, kRecordMagic, 4) != 0) break;
    const uint32_t length = readU32(data + at + 4);
    const uint32_t crc = readU32(data + at + 8);
    if (length < 4 || length > kMaxRecordBytes || at + kRecordHeaderBytes + length > bytes.size())
      break;
    const uint8_t* payload = data + at + kRecordHeaderBytes;
    if (ta::crc32({payload, length}) != crc) break;
    const uint32_t jsonBytes = readU32(payload);
    if (jsonBytes > length - 4 || (length - 4 - jsonBytes) % 4 != 0) break;
    Record r;
    try {
      r.header = nlohmann::json::parse(payload + 4, payload + 4 + jsonBytes);
    } catch (const nlohmann::json::exception&) {
      break;
    }
    if (!r.header.is_object()) break;
    r.values.resize((length - 4 - jsonBytes) / 4);
    if (!r.values.empty())
      std::memcpy(r.values.data(), payload + 4 + jsonBytes, r.values.size() * 4);
    out.push_back(std::move(r));
    at += kRecordHeaderBytes + length;
  }
  if (scan) {
    scan->records = int(out.size());
    scan->validBytes = at;
    scan->fileBytes = bytes.size();
  }
  return out;
}

// Applies one record to the study; the writer and the reader share this, so what a recorder holds
// in memory is what every reader folds in.
class Applier {
 public:
  Applier(Study& study, RecordingInfo& recording, std::string where)
      : s_(study), rec_(recording), where_(std::move(where)) {}

  void apply(const nlohmann::json& h, const std::vector<float>& values) {
    const std::string kind = field<std::string>(h, "kind");
    if (kind == "participant")
      participant(field<std::string>(h, "id"));
    else if (kind == "survey")
      survey(h);
    else if (kind == "trial")
      trial(h, values);
    else if (kind == "discard")
      discard(field<std::string>(h, "id"));
    else if (kind == "edit")
      edit(h);
    else if (kind == "event" && h.contains("event"))
      rec_.events.push_back(h["event"].dump());
    else
      fail("a record kind participant, survey, trial, discard, edit or event, got '" + kind + "'");
  }

 private:
  [[noreturn]] void fail(const std::string& what) const { throw InputError(where_, what); }
  template <class T>
  T field(const nlohmann::json& h, const char* key) const {
    try {
      return h.at(key).get<T>();
    } catch (const nlohmann::json::exception&) {
      fail(std::string("a field '") + key + "'");
    }
  }
  int participantIndex(const std::string& id) const {
    const int p = s_.participantIndex(id);
    if (p < 0) fail("a participant added before, got '" + id + "'");
    return p;
  }
  void participant(const std::string& id) {
    if (id.empty() || s_.participantIndex(id) >= 0) fail("a new participant id, got '" + id + "'");
    s_.participants.push_back(id);
    Survey& sv = s_.survey;
    if (!sv.gestures.empty()) {
      sv.participants = int(s_.participants.size());
      sv.ratings.resize(size_t(sv.participants) * size_t(sv.emotions) * sv.gestures.size(), 0);
    }
  }
  void survey(const nlohmann::json& h) {
    const int p = participantIndex(field<std::string>(h, "participant"));
    const int e = s_.emotionIndex(field<std::string>(h, "emotion"));
    const auto ratings = field<std::vector<int>>(h, "ratings");
    Survey& sv = s_.survey;
    if (e < 0 || sv.gestures.empty() || ratings.size() != sv.gestures.size())
      fail("a survey of a known emotion with one rating per survey gesture");
    for (size_t g = 0; g < ratings.size(); ++g) {
      if (ratings[g] < 0 || ratings[g] > 255) fail("ratings 0..255");
      sv.rating(p, e, int(g)) = uint8_t(ratings[g]);
    }
  }
  void trial(const nlohmann::json& h, const std::vector<float>& values) {
    Trial t;
    t.id = field<std::string>(h, "id");
    t.participant = participantIndex(field<std::string>(h, "participant"));
    const std::string emotion = field<std::string>(h, "emotion");
    t.emotion = emotion.empty() ? -1 : s_.emotionIndex(emotion);
    const std::string gesture = field<std::string>(h, "gesture");
    t.gesture = gesture.empty() ? -1 : s_.gestureIndex(gesture);
    if ((!emotion.empty() && t.emotion < 0) || (!gesture.empty() && t.gesture < 0))
      fail("a trial labelled with the study's emotions and gestures");
    t.sampleRate = field<double>(h, "rate");
    const int64_t T = field<int64_t>(h, "samples");
    const int64_t C = s_.layout.channelCount();
    const int64_t A = s_.layout.hasAccelerometer ? 3 : 0;
    if (T < 0 || uint64_t(values.size()) != uint64_t(T) * uint64_t(C + A))
      fail("a trial of samples x (pressure + accelerometer) values");
    t.pressure.resize(T, C);
    t.accel.resize(s_.layout.hasAccelerometer ? T : 0, 3);
    if (T > 0) {
      std::memcpy(t.pressure.data(), values.data(), size_t(T * C) * 4);
      if (A) std::memcpy(t.accel.data(), values.data() + T * C, size_t(T * 3) * 4);
    }
    if (h.contains("conditions") && h["conditions"].is_object())
      for (const auto& [k, v] : h["conditions"].items())
        if (v.is_string()) t.conditions[k] = v.get<std::string>();
    for (const Trial& other : s_.trials)
      if (other.id == t.id) fail("a trial id not recorded before, got '" + t.id + "'");
    // Where the trial came from (its frames' sequence numbers), logged with it in one record.
    if (h.contains("info") && h["info"].is_object()) {
      nlohmann::json event = {{"event", "trial"}, {"trial", t.id}};
      event.update(h["info"]);
      rec_.events.push_back(event.dump());
    }
    s_.trials.push_back(std::move(t));
  }
  void discard(const std::string& id) {
    auto it = std::find_if(s_.trials.begin(), s_.trials.end(),
                           [&](const Trial& t) { return t.id == id; });
    if (it == s_.trials.end()) fail("a recorded trial to discard, got '" + id + "'");
    s_.trials.erase(it);
  }

  void edit(const nlohmann::json& h) {
    TrialEdit e;
    if (h.contains("trim")) {
      const auto range = field<std::vector<int64_t>>(h, "trim");
      if (range.size() != 2) fail("a trim [first, end]");
      e.trim = true;
      e.first = range[0];
      e.end = range[1];
    }
    e.untrim = h.contains("untrim");
    if (h.contains("note")) {
      e.setNote = true;
      e.note = field<std::string>(h, "note");
    }
    applyTrialEdit(s_, field<std::string>(h, "id"), e, where_);
  }

  Study& s_;
  RecordingInfo& rec_;
  std::string where_;
};

// The whole journal as bytes ("" when missing).
std::string readJournal(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return "";
  return readFile(path, kMaxInputBytes, "recording journal");
}

}  // namespace

void applyTrialEdit(Study& study, const std::string& trialId, const TrialEdit& edit,
                    const std::string& where) {
  const auto it = std::find_if(study.trials.begin(), study.trials.end(),
                               [&](const Trial& t) { return t.id == trialId; });
  if (it == study.trials.end())
    throw InputError(where, "a trial of the study, got '" + trialId + "'");
  if (edit.untrim) untrimTrial(*it);
  if (edit.trim) trimTrial(*it, edit.first, edit.end, where + ": trial '" + trialId + "'");
  if (edit.setNote) it->note = edit.note;
}

std::string journalPath(const std::string& studyPath) {
  return studyPath + ".journal";
}

JournalScan scanJournal(const std::string& path) {
  JournalScan scan;
  readRecords(readJournal(path), &scan);
  return scan;
}

bool foldJournal(Study& study, RecordingInfo& recording, const std::string& studyPath) {
  const std::string path = journalPath(studyPath);
  const std::vector<Record> records = readRecords(readJournal(path), nullptr);
  if (records.empty()) return false;
  const auto text = [](const nlohmann::json& h, const char* key) {
    const auto it = h.find(key);
    return it != h.end() && it->is_string() ? it->get<std::string>() : std::string();
  };
  const nlohmann::json& first = records.front().header;
  if (text(first, "kind") != "journal" || text(first, "token") != recording.token)
    return false;  // a journal left by another study: not this file's
  bool applied = false;
  for (size_t i = 1; i < records.size(); ++i) {
    const Record& r = records[i];
    const std::string where = path + ": record " + std::to_string(i);
    const auto seqField = r.header.find("seq");
    if (seqField == r.header.end() || !seqField->is_number_integer())
      throw InputError(where, "a record number 'seq'");
    const int64_t seq = seqField->get<int64_t>();
    if (seq <= recording.journalThrough) continue;
    try {
      Applier(study, recording, where + " (seq " + std::to_string(seq) + ")")
          .apply(r.header, r.values);
    } catch (const nlohmann::json::exception& e) {
      throw InputError(where, std::string("a well-formed record (") + e.what() + ")");
    }
    recording.journalThrough = seq;
    applied = true;
  }
  return applied;
}

StudyJournal::StudyJournal(const std::string& studyPath)
    : studyPath_(studyPath), path_(journalPath(studyPath)) {
  fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw systemError("cannot open " + path_);
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    ::close(fd_);
    fd_ = -1;
    throw InputError(studyPath, "is being recorded by another process (" + path_ + " is locked)");
  }
}

StudyJournal::~StudyJournal() {
  if (fd_ >= 0) ::close(fd_);
}

void StudyJournal::compact() {
  SaveOptions options;
  options.recording = &recording;
  saveStudy(study, studyPath_, options);  // atomic: the old file, or the new one with every record
  if (::ftruncate(fd_, 0) != 0) throw systemError("cannot empty " + path_);
  seq_ = recording.journalThrough;
  append(nlohmann::json{{"kind", "journal"}, {"token", recording.token}, {"seq", seq_}}.dump(), {});
}

void StudyJournal::close() {
  SaveOptions options;
  options.recording = &recording;
  saveStudy(study, studyPath_, options);
  ::unlink(path_.c_str());  // still locked: no other recorder can have opened it meanwhile
  ::close(fd_);
  fd_ = -1;
}

void StudyJournal::append(const std::string& header, const std::vector<float>& values) {
  const auto start = std::chrono::steady_clock::now();
  std::string payload;
  payload.reserve(4 + header.size() + values.size() * 4);
  putU32(payload, uint32_t(header.size()));
  payload += header;
  payload.append(reinterpret_cast<const char*>(values.data()), values.size() * 4);
  if (payload.size() > kMaxRecordBytes) throw std::runtime_error("a journal record over 1 GiB");
  std::string record(reinterpret_cast<const char*>(kRecordMagic), 4);
  putU32(record, uint32_t(payload.size()));
  putU32(record, ta::crc32({reinterpret_cast<const uint8_t*>(payload.data()), payload.size()}));
  record += payload;
  // Appended at the end (O_APPEND is not used so the lock fd can also truncate).
  off_t at = ::lseek(fd_, 0, SEEK_END);
  if (at < 0) throw systemError("cannot seek " + path_);
  size_t done = 0;
  while (done < record.size()) {
    const ssize_t n = ::pwrite(fd_, record.data() + done, record.size() - done, at + off_t(done));
    if (n < 0) {
      if (errno == EINTR) continue;
      throw systemError("cannot write " + path_);
    }
    done += size_t(n);
  }
  if (sync && ::fdatasync(fd_) != 0) throw systemError("cannot sync " + path_);
  lastAppendSeconds_ = secondsSince(start);
}

void StudyJournal::add(const nlohmann::json& header, const std::vector<float>& values) {
  Applier(study, recording, path_).apply(header, values);  // refuses what a reader would refuse
  append(header.dump(), values);
  recording.journalThrough = ++seq_;
}

void StudyJournal::addParticipant(const std::string& id) {
  add({{"seq", seq_ + 1}, {"kind", "participant"}, {"id", id}}, {});
}

void StudyJournal::addSurvey(int participant, int emotion, const std::vector<uint8_t>& ratings) {
  add({{"seq", seq_ + 1},
       {"kind", "survey"},
       {"participant", study.participants.at(size_t(participant))},
       {"emotion", study.emotions.at(size_t(emotion)).code},
       {"ratings", std::vector<int>(ratings.begin(), ratings.end())}},
      {});
}

void StudyJournal::addTrial(Trial t, const std::string& infoJson) {
  nlohmann::json h = {{"seq", seq_ + 1},
                      {"kind", "trial"},
                      {"id", t.id},
                      {"participant", study.participants.at(size_t(t.participant))},
                      {"emotion", t.emotion >= 0 ? study.emotions.at(size_t(t.emotion)).code : ""},
                      {"gesture", t.gesture >= 0 ? study.gestures.at(size_t(t.gesture)) : ""},
                      {"rate", t.sampleRate},
                      {"samples", t.samples()}};
  if (!t.conditions.empty()) h["conditions"] = t.conditions;
  if (!infoJson.empty()) h["info"] = nlohmann::json::parse(infoJson);
  std::vector<float> values(size_t(t.pressure.size() + t.accel.size()));
  std::copy(t.pressure.data(), t.pressure.data() + t.pressure.size(), values.begin());
  std::copy(t.accel.data(), t.accel.data() + t.accel.size(),
            values.begin() + std::ptrdiff_t(t.pressure.size()));
  add(h, values);
}

void StudyJournal::discardTrial(const std::string& trialId) {
  add({{"seq", seq_ + 1}, {"kind", "discard"}, {"id", trialId}}, {});
}

void StudyJournal::editTrial(const std::string& trialId, const TrialEdit& edit) {
  nlohmann::json h = {{"seq", seq_ + 1}, {"kind", "edit"}, {"id", trialId}};
  if (edit.untrim) h["untrim"] = true;
  if (edit.trim) h["trim"] = {edit.first, edit.end};
  if (edit.setNote) h["note"] = edit.note;
  add(h, {});
}

void StudyJournal::addEvent(const std::string& eventJson) {
  nlohmann::json event;
  try {
    event = nlohmann::json::parse(eventJson);
  } catch (const nlohmann::json::exception&) {
    event = eventJson;
  }
  add({{"seq", seq_ + 1}, {"kind", "event"}, {"event", event}}, {});
}

}  // namespace ta::io
