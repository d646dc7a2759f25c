// A whole recording, as a lab would run it, without hardware: three virtual participants
// (`touchaffect stream --follow-prompts`), two over a serial pseudo-terminal and one over OSC, each
// recorded by `touchaffect record --auto`; the recorder of a serial participant is killed with
// SIGKILL after its first committed trial and resumed. The study then holds every prompted trial,
// its frames equal bit for bit those the virtual robot sent, its labels and survey are the
// protocol's, and `info`, `cv` and `report` run on it.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <thread>

#include "command_runner.hpp"
#include "core/live/stream_protocol.hpp"
#include "core/recording/protocol_runner.hpp"
#include "core/recording/virtual_participant.hpp"
#include "core/simulator/simulator.hpp"
#include "io/protocol_file.hpp"
#include "io/study_h5.hpp"
#include "io/study_journal.hpp"

namespace fs = std::filesystem;
using namespace ta;
using Clock = std::chrono::steady_clock;

namespace {

constexpr int kSimParticipants = 5;
constexpr const char* kSpeed = "60";

const char* kProtocol = R"({
  "name": "two emotions",
  "instructions": "Imagine each emotion; rate; perform.",
  "emotions": [{"name": "distressed", "code": "e1", "valence": -1, "arousal": 1},
               {"name": "relaxed", "code": "e9", "valence": 1, "arousal": -1}],
  "gestures": ["STROKE", "PAT", "POKE", "HOLD", "TAP", {"name": "SLAP", "performed": false}],
  "perform": {"rule": "threshold", "threshold": 4},
  "trial_seconds": 30, "rest_seconds": 0.05, "seed": 7,
  "sensors": {"layout": "haptic-creature", "channels": 56, "accelerometer": true,
              "sample_rate": 50}
})";

// A child process running the binary, its output in files.
struct Child {
  pid_t pid = -1;
  fs::path err;
};

// `stdinFd` (when >= 0) becomes the child's stdin; otherwise /dev/null.
Child spawn(const std::vector<std::string>& args, const fs::path& dir, const std::string& name,
            int stdinFd = -1) {
  Child c;
  c.err = dir / (name + ".err");
  const fs::path out = dir / (name + ".out");
  c.pid = ::fork();
  if (c.pid == 0) {
    const int in = stdinFd >= 0 ? stdinFd : ::open("/dev/null", O_RDONLY);
    const int o = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int e = ::open(c.err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(in, 0);
    ::dup2(o, 1);
    ::dup2(e, 2);
    std::vector<char*> argv;
    std::string bin = TOUCHAFFECT_BINARY;
    argv.push_back(bin.data());
    std::vector<std::string> copy = args;
    for (std::string& a : copy)
      argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(bin.c_str(), argv.data());
    ::_exit(127);
  }
  return c;
}

// The exit code, or -1 after `seconds` (the child is then killed).
int waitFor(const Child& c, double seconds) {
  const auto deadline = Clock::now() + std::chrono::duration<double>(seconds);
  while (Clock::now() < deadline) {
    int status = 0;
    if (::waitpid(c.pid, &status, WNOHANG) == c.pid)
      return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ::kill(c.pid, SIGKILL);
  ::waitpid(c.pid, nullptr, 0);
  return -1;
}

int count(const std::string& text, const std::string& what) {
  int n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1))
    ++n;
  return n;
}

bool waitForPath(const fs::path& p, double seconds) {
  const auto deadline = Clock::now() + std::chrono::duration<double>(seconds);
  while (Clock::now() < deadline) {
    if (fs::exists(p)) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

// The frames a follower sent, by sequence number.
std::map<uint32_t, Frame> sentFrames(const fs::path& log) {
  const std::string bytes = ta::testing::slurp(log);
  FrameDecoder d;
  std::vector<Frame> frames;
  d.feed({reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size()}, frames);
  std::map<uint32_t, Frame> out;
  for (Frame& f : frames)
    out[f.sequence] = std::move(f);
  return out;
}

int freePort() {
  static int next = 30000 + int(::getpid() % 20000);
  return next++;
}

struct Participant {
  std::string id;
  std::string input;   // the recorder's --input
  std::string output;  // the follower's --to
  fs::path sentLog;
  std::string prompts;
};

std::vector<std::string> followerArgs(const Participant& p) {
  return {"stream",
          "--follow-prompts",
          p.prompts,
          "--to",
          p.output,
          "--speed",
          kSpeed,
          "--lead",
          "0.5",
          "--participants",
          std::to_string(kSimParticipants),
          "--sent-log",
          p.sentLog.string()};
}

std::vector<std::string> recorderArgs(const Participant& p, const fs::path& protocol,
                                      const fs::path& study, bool resume) {
  std::vector<std::string> a = {"record",       "--protocol", protocol.string(), "--participant",
                                p.id,           "--input",    p.input,           "-o",
                                study.string(), "--auto",     "--prompts",       p.prompts};
  if (resume) a.push_back("--resume");
  return a;
}

// The trials a participant will be prompted for: the protocol run on the virtual participant's
// survey answers (deterministic: the simulated study's survey model).
int promptedTrials(const Protocol& protocol, const VirtualParticipant& vp, const std::string& id) {
  ProtocolRunner runner(protocol, id);
  runner.acknowledgeInstructions();
  int n = 0;
  while (!runner.done()) {
    if (runner.current().kind == Prompt::Kind::Survey) {
      runner.answerSurvey(
          vp.answerSurvey(protocol, id, protocol.emotions[size_t(runner.current().emotion)].code));
    } else {
      ++n;
      runner.completeTrial();
    }
  }
  return n;
}

// A loaded machine, at its worst: the recorder is not scheduled at all for kStallSeconds in the
// middle of a touch (SIGSTOP .. SIGCONT), while the robot goes on sending. Nothing may be lost:
// the serial port holds the sender back, the OSC socket's buffer holds the datagrams.
constexpr double kStallSeconds = 0.4;

void stallDuringFirstTouch(const Child& recorder, const Child& follower) {
  const auto deadline = Clock::now() + std::chrono::seconds(30);
  while (count(ta::testing::slurp(follower.err), "performing") < 1 && Clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  ::kill(recorder.pid, SIGSTOP);
  std::this_thread::sleep_for(std::chrono::duration<double>(kStallSeconds));
  ::kill(recorder.pid, SIGCONT);
}

}  // namespace

TEST(RecordEndToEnd, ThreeVirtualParticipantsSerialOscKillAndResume) {
  if (!ta::testing::touchaffectBuilt()) GTEST_SKIP() << "the touchaffect binary is not built";
  const fs::path dir = fs::temp_directory_path() / ("ta-record-e2e-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path protocolFile = dir / "protocol.json", study = dir / "study.h5";
  std::ofstream(protocolFile) << kProtocol;

  const Protocol protocol = io::parseProtocol(kProtocol, "protocol");
  SimulatorOptions so;
  so.participants = kSimParticipants;
  const Study sim = simulateStudy(so);
  const VirtualParticipant vp(sim);
  // The recorder killed is that of the serial participant with the most trials (at least 3, so
  // the kill falls between two of them).
  const int killed =
      promptedTrials(protocol, vp, "P01") > promptedTrials(protocol, vp, "P02") ? 0 : 1;
  ASSERT_GE(promptedTrials(protocol, vp, killed ? "P02" : "P01"), 3);

  std::vector<Participant> people;
  for (int k = 0; k < 3; ++k) {
    Participant p;
    p.id = "P0" + std::to_string(k + 1);
    p.prompts = "udp://127.0.0.1:" + std::to_string(freePort());
    p.sentLog = dir / (p.id + ".sent");
    if (k < 2) {
      const std::string link = (dir / (p.id + "-tty")).string();
      p.output = "pty://" + link;
      p.input = "serial://" + link + "?baud=115200";
    } else {
      const std::string port = std::to_string(freePort());
      p.output = "osc.udp://127.0.0.1:" + port;
      p.input = "osc.udp://127.0.0.1:" + port;
    }
    people.push_back(p);
  }

  const auto t0 = Clock::now();
  auto stage = [&](const std::string& what) {
    std::printf("[ record ] %-28s %6.2f s\n", what.c_str(),
                std::chrono::duration<double>(Clock::now() - t0).count());
  };
  for (int k = 0; k < 3; ++k) {
    const Participant& p = people[size_t(k)];
    const Child follower = spawn(followerArgs(p), dir, p.id + "-follow");
    if (k < 2) {
      ASSERT_TRUE(waitForPath(p.output.substr(6), 10)) << "no pty link";
    }
    Child recorder = spawn(recorderArgs(p, protocolFile, study, false), dir, p.id + "-record");
    if (k != killed) stallDuringFirstTouch(recorder, follower);
    if (k == killed) {
      // Kill the recorder for real once its first trial is committed, in the middle of the next.
      const auto deadline = Clock::now() + std::chrono::seconds(30);
      while (count(ta::testing::slurp(recorder.err), "committed") < 1 && Clock::now() < deadline)
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
      std::this_thread::sleep_for(std::chrono::milliseconds(150));
      ::kill(recorder.pid, SIGKILL);
      ASSERT_EQ(waitFor(recorder, 5), 128 + SIGKILL);
      const int committed = count(ta::testing::slurp(recorder.err), "committed");
      ASSERT_GE(committed, 1);
      // The killed recording opens in every command and holds each committed trial.
      const auto info = ta::testing::runTouchaffect("info '" + study.string() + "' --json", dir);
      ASSERT_EQ(info.code, 0) << info.err;
      const Study atKill = io::loadStudy(study.string());
      int mine = 0;
      for (const Trial& t : atKill.trials)
        mine += t.participant == atKill.participantIndex(p.id);
      EXPECT_EQ(mine, committed);
      stage(p.id + " killed after " + std::to_string(committed) + " trials");
      recorder = spawn(recorderArgs(p, protocolFile, study, true), dir, p.id + "-resume");
    }
    ASSERT_EQ(waitFor(recorder, 60), 0) << ta::testing::slurp(recorder.err);
    ASSERT_EQ(waitFor(follower, 10), 0) << ta::testing::slurp(follower.err);
    stage(p.id + " recorded");
  }
  EXPECT_FALSE(fs::exists(io::journalPath(study.string())));  // folded into the file at the end

  io::RecordingInfo rec;
  const Study s = io::loadStudy(study.string(), rec);
  ASSERT_EQ(s.participants, (std::vector<std::string>{"P01", "P02", "P03"}));
  size_t expectedTrials = 0;
  for (int p = 0; p < 3; ++p) {
    // The survey is the simulated participant's; the prompted trials follow from it.
    ProtocolRunner runner(protocol, s.participants[size_t(p)]);
    runner.acknowledgeInstructions();
    while (!runner.done()) {
      const Prompt& prompt = runner.current();
      if (prompt.kind == Prompt::Kind::Survey) {
        const std::string code = protocol.emotions[size_t(prompt.emotion)].code;
        const std::vector<int> answers = vp.answerSurvey(protocol, s.participants[size_t(p)], code);
        for (size_t g = 0; g < answers.size(); ++g)
          EXPECT_EQ(s.survey.rating(p, prompt.emotion, int(g)), answers[g]);
        runner.answerSurvey(answers);
        continue;
      }
      const auto it = std::find_if(s.trials.begin(), s.trials.end(),
                                   [&](const Trial& t) { return t.id == prompt.trialId; });
      EXPECT_NE(it, s.trials.end()) << "missing " << prompt.trialId;
      if (it != s.trials.end()) {
        EXPECT_EQ(it->participant, p);
        EXPECT_EQ(it->emotion, prompt.emotion);
        EXPECT_EQ(s.gestures[size_t(it->gesture)], protocol.gestures[size_t(prompt.gesture)].name);
      }
      ++expectedTrials;
      runner.completeTrial();
    }
  }
  EXPECT_EQ(s.trials.size(), expectedTrials);
  EXPECT_GE(expectedTrials, 3u);

  // Bit for bit: each trial's rows are the frames its participant's robot sent.
  std::vector<std::map<uint32_t, Frame>> sent;
  for (const Participant& p : people)
    sent.push_back(sentFrames(p.sentLog));
  int checked = 0, lost = 0;
  for (const std::string& line : rec.events) {
    const auto e = nlohmann::json::parse(line);
    if (e.value("event", "") != "trial") continue;
    const auto it = std::find_if(s.trials.begin(), s.trials.end(),
                                 [&](const Trial& t) { return t.id == e["trial"]; });
    ASSERT_NE(it, s.trials.end());
    const auto& frames = sent[size_t(it->participant)];
    // The sequence numbers of the trial's rows: first..last, less the gaps the recorder logged
    // (frames a loaded machine lost on the way, counted as missing).
    const uint32_t first = e["first_sequence"], last = e["last_sequence"];
    std::vector<uint32_t> rows;
    std::map<uint32_t, uint32_t> gaps;
    if (e.contains("gaps"))
      for (const auto& g : e["gaps"])
        gaps[g[0].get<uint32_t>()] = g[1].get<uint32_t>();
    for (uint32_t q = first; q <= last; ++q) {
      rows.push_back(q);
      if (gaps.count(q)) q += gaps[q];
    }
    ASSERT_EQ(int64_t(rows.size()), it->samples()) << it->id;
    lost += int(last - first + 1) - int(rows.size());
    EXPECT_FALSE(e.contains("gaps")) << it->id << " lost frames in transit: " << e["gaps"].dump();
    for (size_t row = 0; row < rows.size(); ++row) {
      const auto f = frames.find(rows[row]);
      ASSERT_NE(f, frames.end());
      ASSERT_EQ(std::memcmp(f->second.pressure.data(), it->pressure.row(Eigen::Index(row)).data(),
                            56 * 4),
                0);
      ASSERT_EQ(std::memcmp(f->second.accel.data(), it->accel.row(Eigen::Index(row)).data(), 3 * 4),
                0);
    }
    ++checked;
  }
  EXPECT_EQ(size_t(checked), s.trials.size());
  RecordProperty("frames_lost_inside_trials", lost);
  std::printf(
      "[ record ] %zu trials, every row equal to the frame sent; %d frames lost in transit\n",
      s.trials.size(), lost);

  const auto cv = ta::testing::runTouchaffect(
      "cv '" + study.string() + "' --label emotion --mode pooled --folds 2 --trees 20 -q", dir);
  EXPECT_EQ(cv.code, 0) << cv.err;
  const auto report = ta::testing::runTouchaffect(
      "report '" + study.string() + "' --trees 20 --folds 2 --quiet", dir);
  EXPECT_EQ(report.code, 0) << report.err;
  fs::remove_all(dir);
}

// Trials started and ended by a key on the terminal (`record --boundaries key`), the key arriving
// through a pipe as a foot switch's Enter would: pressed once the trial is prompted, again once
// the recorder says the touch seems over. Each trial is the frames between the two presses.
TEST(RecordEndToEnd, KeyOnStdinStartsAndEndsEachTrial) {
  if (!ta::testing::touchaffectBuilt()) GTEST_SKIP() << "the touchaffect binary is not built";
  const fs::path dir = fs::temp_directory_path() / ("ta-record-key-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path protocolFile = dir / "protocol.json", study = dir / "study.h5";
  std::ofstream(protocolFile) << R"({
    "name": "key", "instructions": "Perform each gesture.",
    "emotions": [{"name": "relaxed", "code": "e9", "valence": 1, "arousal": -1}],
    "gestures": ["STROKE", "PAT"], "survey": false,
    "perform": {"rule": "list", "gestures": ["STROKE", "PAT"]},
    "trial_seconds": 1, "rest_seconds": 0.05, "seed": 7})";
  Participant p;
  p.id = "P01";
  p.prompts = "udp://127.0.0.1:" + std::to_string(freePort());
  p.sentLog = dir / "P01.sent";
  p.output = "pty://" + (dir / "tty").string();
  p.input = "serial://" + (dir / "tty").string();
  std::vector<std::string> follow = followerArgs(p);
  follow[6] = "10";  // --speed: a touch lasts long enough to be bracketed by hand
  follow[8] = "3";   // --lead: the key comes well before the touch
  const Child follower = spawn(follow, dir, "follow");
  ASSERT_TRUE(waitForPath(dir / "tty", 10));
  int keys[2];
  ASSERT_EQ(::pipe(keys), 0);
  std::vector<std::string> args = recorderArgs(p, protocolFile, study, false);
  args.erase(std::find(args.begin(), args.end(), "--auto"));
  args.insert(args.end(), {"--boundaries", "key"});
  const Child recorder = spawn(args, dir, "record", keys[0]);
  ::close(keys[0]);
  auto waitForLine = [&](const std::string& what, int n) {
    const auto deadline = Clock::now() + std::chrono::seconds(20);
    while (count(ta::testing::slurp(recorder.err), what) < n && Clock::now() < deadline)
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    return count(ta::testing::slurp(recorder.err), what) >= n;
  };
  for (int trial = 1; trial <= 2; ++trial) {
    ASSERT_TRUE(waitForLine("prompt: perform", trial));
    ASSERT_EQ(::write(keys[1], "\n", 1), 1);
    ASSERT_TRUE(waitForLine("started by the key", trial));
    ASSERT_TRUE(waitForLine("the touch seems over", trial));
    ASSERT_EQ(::write(keys[1], "\n", 1), 1);
    ASSERT_TRUE(waitForLine("committed", trial)) << ta::testing::slurp(recorder.err);
  }
  ASSERT_EQ(waitFor(recorder, 20), 0) << ta::testing::slurp(recorder.err);
  ::close(keys[1]);
  ASSERT_EQ(waitFor(follower, 10), 0) << ta::testing::slurp(follower.err);

  io::RecordingInfo rec;
  const Study s = io::loadStudy(study.string(), rec);
  ASSERT_EQ(s.trials.size(), 2u);
  const std::map<uint32_t, Frame> sent = sentFrames(p.sentLog);
  int checked = 0;
  for (const std::string& line : rec.events) {
    const auto e = nlohmann::json::parse(line);
    if (e.value("event", "") != "trial") continue;
    const Trial& t = s.trials[size_t(checked++)];
    ASSERT_EQ(t.id, e["trial"]);
    const uint32_t first = e["first_sequence"];
    ASSERT_EQ(t.samples(), int64_t(e["last_sequence"].get<uint32_t>() - first + 1));
    float peak = 0;
    for (int64_t r = 0; r < t.samples(); ++r) {
      ASSERT_EQ(std::memcmp(sent.at(first + uint32_t(r)).pressure.data(), t.pressure.row(r).data(),
                            56 * 4),
                0);
      peak = std::max(peak, t.pressure.row(r).maxCoeff());
    }
    // Rest at both ends: the presses bracket the whole touch.
    EXPECT_LT(t.pressure.row(0).maxCoeff(), peak * 0.2f) << t.id;
    EXPECT_LT(t.pressure.row(t.samples() - 1).maxCoeff(), peak * 0.2f) << t.id;
  }
  EXPECT_EQ(checked, 2);
  fs::remove_all(dir);
}
