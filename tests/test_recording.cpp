// The recording's parts without processes: the protocol file, the protocol runner (order, survey
// rule, resume), the journal (commit, torn tails, folding, compaction), the serial and OSC inputs
// over a pseudo-terminal and loopback, and the plain line of values.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <thread>

#include "core/error.hpp"
#include "core/live/values_line.hpp"
#include "core/recording/protocol_runner.hpp"
#include "core/recording/virtual_participant.hpp"
#include "core/simulator/simulator.hpp"
#include "io/protocol_file.hpp"
#include "io/stream_transport.hpp"
#include "io/study_h5.hpp"
#include "io/study_journal.hpp"

namespace fs = std::filesystem;
using namespace ta;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("ta-recording-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string errorOf(const std::string& json) {
  try {
    io::parseProtocol(json, "p.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

const char* kSmall = R"({"name": "small", "emotions": [{"name": "calm", "code": "c"},
  {"name": "angry", "code": "a"}], "gestures": ["STROKE", "PAT", {"name": "SLAP",
  "performed": false}], "perform": {"rule": "threshold", "threshold": 4}, "repetitions": 2,
  "sensors": {"layout": "channels", "channels": 4, "accelerometer": false, "sample_rate": 100}})";

Trial makeTrial(const std::string& id, int participant, int rows, int channels, float base) {
  Trial t;
  t.id = id;
  t.participant = participant;
  t.emotion = 0;
  t.gesture = 1;
  t.sampleRate = 100;
  t.pressure.resize(rows, channels);
  for (int i = 0; i < rows * channels; ++i)
    t.pressure.data()[i] = base + float(i) * 0.25f;
  return t;
}

}  // namespace

TEST(Protocol, PaperProtocolIsTheDefault) {
  const Protocol p = io::paperProtocol();
  EXPECT_EQ(p.emotions.size(), 9u);
  EXPECT_EQ(p.gestures.size(), 30u);
  EXPECT_EQ(p.performedGestures().size(), 26u);
  EXPECT_EQ(p.rule, PerformRule::Threshold);
  EXPECT_EQ(p.threshold, 4);
  // The canonical JSON round-trips.
  EXPECT_EQ(io::protocolToJson(io::parseProtocol(io::protocolToJson(p), "x")),
            io::protocolToJson(p));
  const Study s = emptyStudyFor(p, io::layoutFor(p.sensors));
  EXPECT_TRUE(s.emotionsOnAffectGrid);
  EXPECT_EQ(s.layout.channelCount(), 56);
  EXPECT_EQ(s.survey.gestures.size(), 30u);
}

TEST(Protocol, BadFilesNameTheField) {
  EXPECT_NE(errorOf("{").find("p.json"), std::string::npos);
  EXPECT_NE(errorOf(R"({"gestures": ["A"]})").find("p.json: .emotions"), std::string::npos);
  EXPECT_NE(
      errorOf(R"({"emotions": [{"name": "x"}], "gestures": ["A", "a"]})").find("gestures[1].name"),
      std::string::npos);
  EXPECT_NE(errorOf(R"({"emotions": [{"name": "x"}], "gestures": ["A"], "repetitions": 0})")
                .find("repetitions"),
            std::string::npos);
  EXPECT_NE(errorOf(R"({"emotions": [{"name": "x"}], "gestures": ["A"],
                        "perform": {"rule": "list", "gestures": ["B"]}})")
                .find("perform.gestures[0]"),
            std::string::npos);
  EXPECT_NE(errorOf(R"({"emotions": [{"name": "x"}], "gestures": ["A"],
                        "sensors": {"layout": "grid", "grid": [0, 3]}})")
                .find("sensors.grid"),
            std::string::npos);
  EXPECT_NE(errorOf(R"({"emotions": [{"name": "x"}], "gestures": ["A"], "survey": false,
                        "perform": {"rule": "threshold"}})")
                .find("perform.rule"),
            std::string::npos);
}

TEST(ProtocolRunner, SeededOrderThresholdRuleAndResume) {
  const Protocol p = io::parseProtocol(kSmall, "small");
  ProtocolRunner a(p, "P01"), b(p, "P01");
  EXPECT_EQ(a.emotionOrder(), b.emotionOrder());
  EXPECT_EQ(a.current().kind, Prompt::Kind::Instructions);
  a.acknowledgeInstructions();
  ASSERT_EQ(a.current().kind, Prompt::Kind::Survey);
  const int first = a.current().emotion;
  EXPECT_THROW(a.answerSurvey({5, 9, 1}), std::invalid_argument);
  a.answerSurvey({5, 2, 5});  // STROKE performed; PAT below threshold; SLAP surveyed only
  std::vector<std::string> ids;
  while (a.current().kind == Prompt::Kind::Perform) {
    EXPECT_EQ(a.current().emotion, first);
    EXPECT_EQ(p.gestures[size_t(a.current().gesture)].name, "STROKE");
    ids.push_back(a.current().trialId);
    a.completeTrial();
  }
  EXPECT_EQ(ids.size(), 2u);  // two repetitions
  ASSERT_EQ(a.current().kind, Prompt::Kind::Survey);
  const int step = a.current().step;

  // A fresh runner given what the study holds lands on the same step.
  std::vector<std::vector<int>> answers(2);
  answers[size_t(first)] = {5, 2, 5};
  ProtocolRunner r(p, "P01");
  r.restore(answers, ids);
  EXPECT_EQ(r.current().kind, Prompt::Kind::Survey);
  EXPECT_EQ(r.current().step, step);
  EXPECT_NE(r.current().emotion, first);
  // With one trial recorded, the second repetition is next.
  ProtocolRunner half(p, "P01");
  half.restore(answers, {ids[0]});
  EXPECT_EQ(half.current().trialId, ids[1]);
}

TEST(StudyJournal, CommitsFoldAndSurviveATornTail) {
  const fs::path dir = scratch("journal");
  const std::string path = (dir / "s.h5").string();
  const Protocol p = io::parseProtocol(kSmall, "small");
  uintmax_t lastRecordStart = 0;
  {
    io::StudyJournal j(path);
    j.study = emptyStudyFor(p, io::layoutFor(p.sensors));
    j.recording.protocol = io::protocolToJson(p);
    j.recording.token = "t1";
    j.compact();
    EXPECT_THROW(io::StudyJournal second(path), InputError);  // one recorder at a time
    j.addParticipant("P01");
    j.addSurvey(0, 1, {5, 4, 1});
    j.addTrial(makeTrial("P01-c-PAT", 0, 30, 4, 1.f), R"({"first_sequence": 7})");
    lastRecordStart = fs::file_size(io::journalPath(path));
    j.addTrial(makeTrial("P01-c-STROKE", 0, 20, 4, 2.f));
    // Killed here: the study file is the empty one, the journal holds the rest.
  }
  io::RecordingInfo rec;
  Study s = io::loadStudy(path, rec);
  ASSERT_EQ(s.trials.size(), 2u);
  EXPECT_EQ(s.trials[0].pressure(29, 3), 1.f + float(29 * 4 + 3) * 0.25f);
  EXPECT_EQ(s.survey.rating(0, 1, 1), 4);
  ASSERT_EQ(rec.events.size(), 1u);
  EXPECT_NE(rec.events[0].find("\"first_sequence\":7"), std::string::npos);

  // Cut the journal anywhere inside its last record: the earlier trials are all there.
  const std::string journal = io::journalPath(path);
  const auto full = fs::file_size(journal);
  const io::JournalScan scan = io::scanJournal(journal);
  EXPECT_EQ(scan.validBytes, full);
  const std::string bytes = [&] {
    std::ifstream in(journal, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }();
  // Every cut inside the last record, as a kill during its write leaves it.
  for (size_t cut = lastRecordStart; cut < full; cut += 7) {
    std::ofstream(journal, std::ios::binary | std::ios::trunc).write(bytes.data(), long(cut));
    const Study torn = io::loadStudy(path);
    EXPECT_EQ(torn.trials.size(), 1u) << "cut at " << cut;
  }
  std::ofstream(journal, std::ios::binary | std::ios::trunc).write(bytes.data(), long(full));

  // Compaction writes everything into the file; a journal left behind is never folded twice.
  {
    io::StudyJournal j(path);
    j.study = io::loadStudy(path, j.recording);
    j.compact();
    j.addTrial(makeTrial("P01-a-PAT", 0, 10, 4, 3.f));
  }
  const Study after = io::loadStudy(path);
  EXPECT_EQ(after.trials.size(), 3u);
  fs::remove_all(dir);
}

TEST(ValuesLine, ParsesPressureThenAccelerometer) {
  Frame f;
  ASSERT_TRUE(parseValuesLine("12, 0.5;7 -0.01 0.02 0.98", 3, f));
  EXPECT_EQ(f.pressure, (std::vector<float>{12.f, 0.5f, 7.f}));
  EXPECT_EQ(f.accel, (std::vector<float>{-0.01f, 0.02f, 0.98f}));
  EXPECT_FALSE(parseValuesLine("1 2 x", 0, f));
  EXPECT_FALSE(parseValuesLine("1 2 3", 3, f));
  EXPECT_FALSE(parseValuesLine("1 nan", 0, f));
}

namespace {

std::vector<Frame> receiveAll(io::FrameReceiver& rx, size_t want) {
  std::vector<Frame> got;
  for (int i = 0; i < 200 && got.size() < want; ++i) {
    std::vector<io::ReceivedFrame> batch;
    rx.receive(batch, 10);
    for (auto& r : batch)
      got.push_back(std::move(r.frame));
  }
  return got;
}

Frame sampleFrame(uint32_t seq, int channels) {
  Frame f;
  f.sequence = seq;
  f.flags = seq == 0 ? kFrameFlagRestart : 0;
  f.timestampUs = seq * 20000ull;
  for (int c = 0; c < channels; ++c)
    f.pressure.push_back(float(seq) * 1.5f + float(c) / 3.f);
  f.accel = {0.1f, -0.2f, 1.f / 3.f};
  return f;
}

}  // namespace

TEST(SerialInput, BinaryFramesAndValueLinesOverAPseudoTerminal) {
  const fs::path dir = scratch("serial");
  const std::string link = (dir / "tty").string();
  auto tx = io::FrameSender::open(io::StreamAddress::parse("pty://" + link));
  auto rx = io::FrameReceiver::open(io::StreamAddress::parse("serial://" + link + "?baud=115200"));
  for (uint32_t s = 0; s < 20; ++s)
    tx->send(sampleFrame(s, 56));
  const std::vector<Frame> got = receiveAll(*rx, 20);
  ASSERT_EQ(got.size(), 20u);
  for (uint32_t s = 0; s < 20; ++s) {
    EXPECT_EQ(got[s].sequence, s);
    EXPECT_EQ(got[s].pressure, sampleFrame(s, 56).pressure);  // bit for bit
    EXPECT_EQ(got[s].accel, sampleFrame(s, 56).accel);
  }
  EXPECT_TRUE(rx->connected());

  // A board printing lines of values (3 accelerometer values last).
  auto tx2 = io::FrameSender::open(io::StreamAddress::parse("pty://" + link + "2"));
  auto rx2 = io::FrameReceiver::open(
      io::StreamAddress::parse("serial://" + link + "2?baud=9600&format=text&accel=3"));
  tx2->sendRaw({'1', ',',  '2', ',', '0', '.', '5', ',', '0', ',', '1', '\r', '\n',
                'x', '\n', '4', ' ', '5', ' ', '0', ' ', '0', ' ', '1', '\n'});
  const std::vector<Frame> lines = receiveAll(*rx2, 2);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0].pressure, (std::vector<float>{1.f, 2.f}));
  EXPECT_EQ(lines[1].accel, (std::vector<float>{0.f, 0.f, 1.f}));
  EXPECT_EQ(lines[1].sequence, 1u);
  EXPECT_EQ(rx2->stats().malformed, 1u);

  // The device goes away (the sender closes the pty): reported as disconnected.
  tx.reset();
  for (int i = 0; i < 100 && rx->connected(); ++i) {
    std::vector<io::ReceivedFrame> batch;
    rx->receive(batch, 10);
  }
  EXPECT_FALSE(rx->connected());
  fs::remove_all(dir);
}

TEST(OscInput, OneMessageOfFloatsPerFrame) {
  auto rx = io::FrameReceiver::open(io::StreamAddress::parse("osc.udp://127.0.0.1:0?accel=3"));
  ASSERT_GT(rx->port(), 0);
  auto tx = io::FrameSender::open(
      io::StreamAddress::parse("osc.udp://127.0.0.1:" + std::to_string(rx->port())));
  for (uint32_t s = 0; s < 10; ++s)
    tx->send(sampleFrame(s, 56));
  const std::vector<Frame> got = receiveAll(*rx, 10);
  ASSERT_EQ(got.size(), 10u);
  for (uint32_t s = 0; s < 10; ++s) {
    EXPECT_EQ(got[s].sequence, s);
    EXPECT_EQ(got[s].pressure, sampleFrame(s, 56).pressure);
    EXPECT_EQ(got[s].accel, sampleFrame(s, 56).accel);
  }
}

TEST(Addresses, SerialAndOscFormsAndErrors) {
  const auto a = io::StreamAddress::parse("serial:///dev/ttyACM0?baud=57600&format=binary");
  EXPECT_EQ(a.kind, io::StreamAddress::Kind::Serial);
  EXPECT_EQ(a.device, "/dev/ttyACM0");
  EXPECT_EQ(a.baud, 57600);
  EXPECT_EQ(io::StreamAddress::parse("osc.udp://127.0.0.1:9000").port, 9000);
  EXPECT_THROW(io::StreamAddress::parse("serial://ttyACM0"), InputError);
  EXPECT_THROW(io::StreamAddress::parse("serial:///dev/x?baud=12"), InputError);
  EXPECT_THROW(io::StreamAddress::parse("serial:///dev/x?parity=odd"), InputError);
  EXPECT_THROW(io::StreamAddress::parse("osc.udp://127.0.0.1"), InputError);
  EXPECT_THROW(io::FrameReceiver::open(io::StreamAddress::parse("serial:///nonexistent/tty")),
               std::runtime_error);
}
