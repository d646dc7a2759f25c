#include "app/gui/record_panel.hpp"

#include <imgui.h>

#include "views/chart.hpp"
#include "views/style.hpp"

namespace ta::app {

const std::vector<std::pair<const char*, int>>& RecordPanel::boundaryKeys() {
  static const std::vector<std::pair<const char*, int>> keys = {{"Space", ImGuiKey_Space},
                                                                {"Enter", ImGuiKey_Enter},
                                                                {"Page Down", ImGuiKey_PageDown},
                                                                {"Page Up", ImGuiKey_PageUp},
                                                                {"Tab", ImGuiKey_Tab}};
  return keys;
}

RecordPanel::~RecordPanel() {
  stop();
}

void RecordPanel::start(const RecordOptions& options) {
  stop();
  message_.clear();
  stop_.store(false);
  running_.store(true);
  injected_ = false;
  const std::string keyName = boundaryKeys()[size_t(boundaryKey_)].first;
  worker_ = std::thread([this, options, keyName] {
    try {
      const RecordResult r = runRecording(
          options, stop_,
          [this, keyName](const RecordStatus& s) {
            auto copy = std::make_shared<views::RecordSnapshot>(s);
            copy->keyName = keyName;
            std::lock_guard lock(mutex_);
            snapshot_ = std::move(copy);
          },
          &control_);
      std::lock_guard lock(mutex_);
      message_ = std::to_string(r.trialsRecorded) + " trials recorded, " +
                 std::to_string(r.trialsInStudy) + " in " + options.output;
    } catch (const std::exception& e) {
      std::lock_guard lock(mutex_);
      message_ = e.what();
    }
    running_.store(false);
  });
}

void RecordPanel::scheduleStart(const RecordOptions& options, double seconds) {
  scheduled_ = options;
  scheduledAt_ = std::chrono::steady_clock::now() +
                 std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                     std::chrono::duration<double>(seconds));
}

void RecordPanel::stop() {
  stop_.store(true);
  if (worker_.joinable()) worker_.join();
}

void RecordPanel::show(std::shared_ptr<const views::RecordSnapshot> snapshot,
                       bool participantOnly) {
  std::lock_guard lock(mutex_);
  snapshot_ = std::move(snapshot);
  injected_ = true;
  participantOnly_ = participantOnly;
}

std::shared_ptr<const views::RecordSnapshot> RecordPanel::latest() const {
  std::lock_guard lock(mutex_);
  return snapshot_;
}

void RecordPanel::apply(const views::RecordActions& a) {
  if (injected_) return;
  if (a.surveyAnswer) control_.answerSurvey(*a.surveyAnswer);
  if (a.acknowledge) control_.acknowledge();
  if (a.pause) control_.setPaused(*a.pause);
  if (a.redoLast) control_.redoLast();
  if (!a.discard.empty()) control_.discard(a.discard);
  if (a.select) control_.select(*a.select);
  if (a.edit) control_.editTrial(*a.edit);
}

void RecordPanel::drawForm(float scale) {
  ImGui::PushFont(views::fonts().title);
  ImGui::TextUnformatted("Record a participant");
  ImGui::PopFont();
  ImGui::TextColored(views::toVec4(views::palette::muted),
                     "Runs the protocol and records each trial as it ends (docs/recording.md).");
  ImGui::PushItemWidth(420 * scale);
  ImGui::InputText("protocol file (empty: the paper's)", protocol_, sizeof protocol_);
  ImGui::InputText("participant", participant_, sizeof participant_);
  ImGui::InputText("input", input_, sizeof input_);
  ImGui::InputText("study file", output_, sizeof output_);
  ImGui::InputText("prompt channel (udp://, optional)", prompts_, sizeof prompts_);
  ImGui::PopItemWidth();
  ImGui::Checkbox("resume this participant", &resume_);
  ImGui::SetNextItemWidth(160 * scale);
  ImGui::Combo("trials start and end by", &boundaries_, "the segmenter (a touch)\0a key\0");
  if (boundaries_ == 1) {
    ImGui::SameLine();
    ImGui::SetNextItemWidth(120 * scale);
    if (ImGui::BeginCombo("key", boundaryKeys()[size_t(boundaryKey_)].first)) {
      for (int i = 0; i < int(boundaryKeys().size()); ++i)
        if (ImGui::Selectable(boundaryKeys()[size_t(i)].first, i == boundaryKey_)) boundaryKey_ = i;
      ImGui::EndCombo();
    }
  }
  if (ImGui::Button("Start recording")) {
    RecordOptions o;
    o.protocolPath = protocol_;
    o.participant = participant_;
    o.input = input_;
    o.output = output_;
    o.prompts = prompts_;
    o.resume = resume_;
    o.boundaries =
        boundaries_ == 1 ? RecordOptions::Boundaries::Key : RecordOptions::Boundaries::Segmenter;
    o.quiet = true;
    start(o);
  }
}

// The boundary key, pressed while a trial is prompted (not while typing in a field; Space on the
// instructions is the participant's "begin").
void RecordPanel::pollBoundaryKey(const views::RecordSnapshot& s) {
  if (injected_ || !s.keyBoundaries || s.resting || s.paused ||
      s.prompt.kind != Prompt::Kind::Perform || ImGui::GetIO().WantTextInput)
    return;
  const int key = ImGui::GetKeyIndex(boundaryKeys()[size_t(boundaryKey_)].second);
  if (key >= 0 && ImGui::IsKeyPressed(key, false)) control_.boundaryKey();
}

void RecordPanel::draw(float scale) {
  if (scheduled_ && std::chrono::steady_clock::now() >= scheduledAt_) {
    start(*scheduled_);
    scheduled_.reset();
  }
  const auto s = latest();
  std::string message;
  {
    std::lock_guard lock(mutex_);
    message = message_;
  }
  if (!s || (!running() && !injected_)) {
    drawForm(scale);
    if (!message.empty()) ImGui::TextWrapped("%s", message.c_str());
    return;
  }
  pollBoundaryKey(*s);
  if (!injected_) {
    ImGui::Checkbox("participant screen only", &participantOnly_);
    ImGui::SameLine();
    if (ImGui::Button("Stop")) stop();
  }
  if (participantOnly_) {
    ImGui::BeginChild("participant", ImVec2(0, 0), false);
    apply(participantScreen_.draw(*s, scale));
    ImGui::EndChild();
    return;
  }
  const ImVec2 avail = ImGui::GetContentRegionAvail();
  const float side = avail.x * 0.62f;
  ImGui::BeginChild("researcher", ImVec2(side, 0), true);
  apply(researcher_.draw(*s, scale));
  ImGui::EndChild();
  ImGui::SameLine();
  ImGui::BeginChild("participant", ImVec2(0, 0), true);
  ImGui::TextColored(views::toVec4(views::palette::muted), "participant's screen");
  apply(participantScreen_.draw(*s, scale));
  ImGui::EndChild();
}

}  // namespace ta::app
