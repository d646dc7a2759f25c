// The Record tab and the participant's screen, on a real recording: the recorder runs on a thread
// (as in the GUI) over a virtual serial port; this test plays the participant through the GUI's
// own control path (instructions acknowledged, surveys answered) while a virtual participant
// performs on the port. Captured moments are rendered headless; with TOUCHAFFECT_SCREENSHOT_DIR
// set, the images are written there (the README's screenshots/record_*.png).
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "app/gui/gui.hpp"
#include "app/gui/record_panel.hpp"
#include "app/platform/platform.hpp"
#include "app/record/recorder.hpp"
#include "core/recording/virtual_participant.hpp"
#include "core/simulator/simulator.hpp"
#include "core/study_edit.hpp"
#include "io/png.hpp"
#include "io/protocol_file.hpp"
#include "io/stream_transport.hpp"
#include "io/study_h5.hpp"
#include "views/record_view.hpp"
#include "views/style.hpp"

namespace fs = std::filesystem;
using namespace ta;
using Clock = std::chrono::steady_clock;

namespace {

const char* kProtocol = R"({
  "name": "two emotions",
  "instructions": "For each emotion, imagine you feel it. Rate how likely you would be to touch the robot with each gesture, then perform the ones you rated 4 or 5.",
  "emotions": [{"name": "pleased", "code": "e6", "valence": 1, "arousal": 0},
               {"name": "distressed", "code": "e1", "valence": -1, "arousal": 1}],
  "gestures": ["STROKE", "PAT", "HOLD", "POKE", "TAP"],
  "trial_seconds": 30, "rest_seconds": 0.05, "seed": 3
})";

struct Captured {
  std::shared_ptr<const views::RecordSnapshot> instructions, survey, perform;
};

// Draws `body` in a full-size window for two frames and returns the second one's pixels.
template <class Body>
io::Image render(app::Platform& platform, int w, int h, Body body) {
  for (int f = 0; f < 2; ++f) {
    platform.beginFrame(0);
    ImGui::SetNextWindowPos(ImVec2(0, 0));
    ImGui::SetNextWindowSize(ImVec2(float(w), float(h)));
    ImGui::Begin("shot", nullptr, ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoSavedSettings);
    body();
    ImGui::End();
    if (f == 0)
      platform.discardFrame();
    else
      platform.endFrame();
  }
  return platform.capture();
}

bool varied(const io::Image& im) {
  size_t differing = 0;
  for (size_t i = 4; i < im.rgba.size(); i += 4)
    differing += im.rgba[i] != im.rgba[0];
  return differing > im.rgba.size() / 400;
}

void save(const io::Image& im, const std::string& name) {
  if (const char* dir = std::getenv("TOUCHAFFECT_SCREENSHOT_DIR"))
    io::writePng((fs::path(dir) / name).string(), im);
}

}  // namespace

TEST(GuiRecord, ARealRecordingThroughTheGuiControls) {
  const fs::path dir = fs::temp_directory_path() / ("ta-gui-record-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "protocol.json") << kProtocol;
  const Protocol protocol = io::loadProtocol((dir / "protocol.json").string());
  SimulatorOptions so;
  so.participants = 5;
  const Study sim = simulateStudy(so);
  VirtualParticipant robot(sim, 4);
  // The virtual serial port, under a name that reads well in the screenshots.
  const fs::path tty = fs::temp_directory_path() / "touchaffect-robot-tty";
  auto port = io::FrameSender::open(io::StreamAddress::parse("pty://" + tty.string()));

  app::RecordOptions o;
  o.protocolPath = (dir / "protocol.json").string();
  o.participant = "P01";
  o.input = "serial://" + tty.string();
  o.output = (dir / "study.h5").string();
  o.quiet = true;
  app::RecordControl control;
  std::atomic<bool> stop{false};
  std::mutex m;
  std::shared_ptr<const views::RecordSnapshot> latest;
  std::thread recorder([&] {
    app::runRecording(
        o, stop,
        [&](const app::RecordStatus& s) {
          auto copy = std::make_shared<const views::RecordSnapshot>(s);
          std::lock_guard lock(m);
          latest = copy;
        },
        &control);
  });

  Captured shots;
  int handledStep = -1;
  const auto start = Clock::now(), deadline = start + std::chrono::seconds(60);
  const double framePeriod = 1.0 / (robot.sampleRate() * 40);  // 40 x real time
  Frame frame;
  while (Clock::now() < deadline) {
    std::shared_ptr<const views::RecordSnapshot> s;
    {
      std::lock_guard lock(m);
      s = latest;
    }
    if (s && s->done) break;
    if (s && !s->resting && s->prompt.step != handledStep) {
      handledStep = s->prompt.step;
      if (s->prompt.kind == Prompt::Kind::Instructions) {
        shots.instructions = s;
        control.acknowledge();
      } else if (s->prompt.kind == Prompt::Kind::Survey) {
        if (!shots.survey) shots.survey = s;
        control.answerSurvey(
            robot.answerSurvey(protocol, "P01", protocol.emotions[size_t(s->prompt.emotion)].code));
      } else if (s->prompt.kind == Prompt::Kind::Perform) {
        robot.perform(robot.trialFor("P01", protocol.emotions[size_t(s->prompt.emotion)].code,
                                     s->gestureName, s->prompt.repetition),
                      0.5);
      }
    }
    if (s && s->touching && s->trials.size() >= 2 && !shots.perform) shots.perform = s;
    const double t = std::chrono::duration<double>(Clock::now() - start).count();
    while (double(robot.framesSent()) * framePeriod < t) {
      robot.next(frame);
      port->send(frame);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  stop.store(true);
  recorder.join();
  ASSERT_TRUE(latest && latest->done) << "the protocol did not finish";
  ASSERT_TRUE(shots.instructions && shots.survey && shots.perform);
  const Study recorded = io::loadStudy(o.output);
  EXPECT_EQ(int(recorded.trials.size()), latest->trialsRecorded);
  EXPECT_GE(recorded.trials.size(), 2u);

  app::PlatformOptions po;
  po.width = 1280, po.height = 800;
  po.fixedDeltaTime = 1.0f / 60;
  auto platform = app::createHeadlessPlatform(po);
  // The app on the study just recorded (a small forest, trained before the screenshots).
  AnalysisOptions ao;
  ao.forest.trees = 50;
  ao.folds = 2;
  app::App app(*platform, std::make_shared<const Study>(recorded), "", ao);
  for (int i = 0; i < 3; ++i) {
    platform->beginFrame(0);
    app.frame();
    platform->discardFrame();
  }
  ASSERT_TRUE(app.trainer()->waitIdle(std::chrono::seconds(60)));

  // The survey answered with the keys: one digit per gesture, one a frame.
  views::ParticipantScreen screen;
  std::optional<std::vector<int>> typed;
  for (size_t g = 0; g < shots.survey->surveyGestures.size() + 1 && !typed; ++g) {
    platform->beginFrame(0);
    if (g > 0) ImGui::GetIO().AddInputCharacter(ImWchar('1' + int(g % 5)));
    ImGui::SetNextWindowPos(ImVec2(0, 0));
    ImGui::SetNextWindowSize(ImVec2(1280, 800));
    ImGui::Begin("keys", nullptr, ImGuiWindowFlags_NoDecoration);
    typed = screen.draw(*shots.survey, 1.0f).surveyAnswer;
    ImGui::End();
    platform->discardFrame();
  }
  ASSERT_TRUE(typed.has_value());
  EXPECT_EQ(*typed, (std::vector<int>{2, 3, 4, 5, 1}));

  const struct {
    const char* file;
    std::shared_ptr<const views::RecordSnapshot> snapshot;
  } prompts[] = {{"record_instructions.png", shots.instructions},
                 {"record_survey.png", shots.survey},
                 {"record_prompt.png", shots.perform}};
  for (const auto& p : prompts) {
    views::ParticipantScreen participant;
    const io::Image im = render(*platform, 1280, 800, [&] { participant.draw(*p.snapshot, 1.0f); });
    EXPECT_TRUE(varied(im)) << p.file;
    save(im, p.file);
  }
  // The researcher's Record tab, in the app, at the moment of a touch.
  app.recordPanel().show(shots.perform, false);
  app.commands().push(views::SelectTabCommand{"record"});
  io::Image tab;
  for (int f = 0; f < 2; ++f) {
    platform->beginFrame(0);
    app.frame();
    if (f == 0)
      platform->discardFrame();
    else
      platform->endFrame();
  }
  tab = platform->capture();
  EXPECT_TRUE(varied(tab));
  save(tab, "record.png");
  fs::remove_all(dir);
}

// Trials started and ended by a key: the Record tab runs a real recording over a virtual serial
// port with --boundaries key, and this test presses Space in the tab (through ImGui's key state,
// as the keyboard or a foot switch does) before each touch and after it. Each trial is then the
// frames between the two presses: the whole touch, rest on both sides, every row as sent.
TEST(GuiRecord, SpaceStartsAndEndsEachTrial) {
  const fs::path dir =
      fs::temp_directory_path() / ("ta-gui-record-key-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "protocol.json") << R"({
    "name": "key", "instructions": "Perform each gesture.",
    "emotions": [{"name": "pleased", "code": "e6", "valence": 1, "arousal": 0}],
    "gestures": ["STROKE", "PAT"], "survey": false,
    "perform": {"rule": "list", "gestures": ["STROKE", "PAT"]},
    "trial_seconds": 1, "rest_seconds": 0.05, "seed": 3})";
  SimulatorOptions so;
  so.participants = 3;
  const Study sim = simulateStudy(so);
  VirtualParticipant robot(sim, 5);
  const fs::path tty = dir / "tty";
  auto port = io::FrameSender::open(io::StreamAddress::parse("pty://" + tty.string()));

  app::PlatformOptions po;
  po.width = 1000, po.height = 700;
  po.fixedDeltaTime = 1.0f / 60;
  auto platform = app::createHeadlessPlatform(po);
  views::applyStyle(1.0f);
  ImGuiIO& io = ImGui::GetIO();
  if (io.KeyMap[ImGuiKey_Space] < 0) io.KeyMap[ImGuiKey_Space] = 32;  // as the GLFW backend maps it
  const int space = io.KeyMap[ImGuiKey_Space];

  app::RecordPanel panel;
  app::RecordOptions o;
  o.protocolPath = (dir / "protocol.json").string();
  o.participant = "P01";
  o.input = "serial://" + tty.string();
  o.output = (dir / "study.h5").string();
  o.boundaries = app::RecordOptions::Boundaries::Key;
  o.quiet = true;
  panel.start(o);

  std::map<uint32_t, Frame> sent;
  bool pressSpace = false, edited = false, traceShown = false;
  int presses = 0, handledStep = -1, trialsTouched = 0;
  enum { Idle, Started, Performing } phase = Idle;
  const double framePeriod = 1.0 / (robot.sampleRate() * 20);  // 20 x real time
  const auto start = Clock::now(), deadline = start + std::chrono::seconds(60);
  Frame frame;
  while (Clock::now() < deadline) {
    platform->beginFrame(0);
    io.KeysDown[space] = pressSpace;
    ImGui::SetNextWindowPos(ImVec2(0, 0));
    ImGui::SetNextWindowSize(ImVec2(1000, 700));
    ImGui::Begin("tab", nullptr, ImGuiWindowFlags_NoDecoration);
    panel.draw(1.0f);
    ImGui::End();
    platform->discardFrame();
    if (pressSpace) ++presses;
    pressSpace = false;

    const auto s = panel.latest();
    if (s && s->done) break;
    // The first trial, once committed, is trimmed and annotated through the tab's control path
    // (its trial editor's Trim and Save note), while the recording goes on.
    if (s && s->trials.size() == 1 && !edited) {
      const auto& row = s->trials[0];
      panel.control().select(row.id);
      views::TrialEditAction trim;
      trim.trial = row.id;
      trim.edit.trim = true;
      trim.edit.first = 2;
      trim.edit.end = row.recordedFrames - 3;
      panel.control().editTrial(trim);
      views::TrialEditAction note;
      note.trial = row.id;
      note.edit.setNote = true;
      note.edit.note = "started a little early";
      panel.control().editTrial(note);
      edited = true;
    }
    if (s && s->trials.size() == 1 && s->trials[0].frames < s->trials[0].recordedFrames &&
        s->selectedTrial == s->trials[0].id)
      traceShown = s->selectedTrace.size() == size_t(s->trials[0].recordedFrames) &&
                   s->selectedFrames && s->selectedFrames->rows() == s->trials[0].recordedFrames &&
                   s->selectedFrames->row(0).sum() == s->selectedTrace[0];
    if (s && !s->resting && s->prompt.kind != Prompt::Kind::Perform &&
        s->prompt.step != handledStep) {
      handledStep = s->prompt.step;
      if (s->prompt.kind == Prompt::Kind::Instructions) panel.control().acknowledge();
    }
    if (s && !s->resting && s->prompt.kind == Prompt::Kind::Perform) {
      if (phase == Idle && !s->keyTrialOpen && s->prompt.step != handledStep) {
        handledStep = s->prompt.step;
        pressSpace = true;  // start the trial, then the touch begins
        phase = Started;
      } else if (phase == Started && s->keyTrialOpen) {
        robot.perform(robot.trialFor("P01", "e6", s->gestureName, 0), 0.3);
        phase = Performing;
        ++trialsTouched;
      } else if (phase == Performing && !robot.performing()) {
        pressSpace = true;  // the touch is over: end the trial
        phase = Idle;
      }
    }
    const double t = std::chrono::duration<double>(Clock::now() - start).count();
    while (double(robot.framesSent()) * framePeriod < t) {
      robot.next(frame);
      port->send(frame);
      sent[frame.sequence] = frame;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  panel.stop();
  const auto s = panel.latest();
  ASSERT_TRUE(s && s->done) << "the protocol did not finish";
  EXPECT_EQ(trialsTouched, 2);
  EXPECT_EQ(presses, 4);
  EXPECT_TRUE(traceShown);

  io::RecordingInfo rec;
  const Study recorded = io::loadStudy(o.output, rec);
  ASSERT_EQ(recorded.trials.size(), 2u);
  for (const std::string& line : rec.events) {
    const auto e = nlohmann::json::parse(line);
    if (e.value("event", "") != "trial") continue;
    const auto it = std::find_if(recorded.trials.begin(), recorded.trials.end(),
                                 [&](const Trial& t) { return t.id == e["trial"]; });
    ASSERT_NE(it, recorded.trials.end());
    const uint32_t first = e["first_sequence"];
    const SignalMatrix recordedRows = recordedPressure(*it);
    const int64_t n = recordedRows.rows();
    ASSERT_EQ(n, int64_t(e["last_sequence"].get<uint32_t>() - first + 1));
    float peak = 0;
    for (int64_t r = 0; r < n; ++r) {
      const Frame& f = sent.at(first + uint32_t(r));
      ASSERT_EQ(std::memcmp(f.pressure.data(), recordedRows.row(r).data(), 56 * 4), 0);
      peak = std::max(peak, recordedRows.row(r).maxCoeff());
    }
    // Rest at both ends (the key came before the touch and after it), a touch between.
    EXPECT_LT(recordedRows.row(0).maxCoeff(), peak * 0.2f) << it->id;
    EXPECT_LT(recordedRows.row(n - 1).maxCoeff(), peak * 0.2f) << it->id;
    if (it == recorded.trials.begin()) {  // trimmed and annotated: every recorded frame kept
      EXPECT_EQ(trimFirst(*it), 2);
      EXPECT_EQ(it->pressure, recordedRows.middleRows(2, n - 5));
      EXPECT_EQ(it->note, "started a little early");
    } else {
      EXPECT_FALSE(isTrimmed(*it));
    }
  }
  fs::remove_all(dir);
}
