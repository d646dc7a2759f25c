#include "app/gui/live_panel.hpp"

#include <imgui.h>

#include <chrono>
#include <sstream>

#include "io/atomic_file.hpp"
#include "io/live_model.hpp"

namespace ta::app {

namespace {
std::string csvField(const std::string& text) {
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string out = "\"";
  for (char c : text)
    out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}
}  // namespace

std::string saveSession(const views::LiveSnapshot& s, const std::string& path) {
  std::ostringstream csv;
  csv << "touch,seconds,emotion,gesture,probability,true_trial,true_emotion,true_gesture,"
         "emotion_verdict,gesture_verdict\n";
  const auto emotionName = [&](int i) {
    return s.model && i >= 0 && i < int(s.model->emotions.size())
               ? s.model->emotions[size_t(i)].name
               : std::string();
  };
  const auto gestureName = [&](int i) {
    return s.model && i >= 0 && i < int(s.model->gestures.size()) ? s.model->gestures[size_t(i)]
                                                                  : std::string();
  };
  for (const auto& d : s.decisions) {
    csv << d.touch << ',' << d.seconds << ',' << csvField(emotionName(d.emotion)) << ','
        << csvField(gestureName(d.gesture)) << ',' << d.probability << ',';
    if (d.truth && s.model)
      csv << d.truth->trial << ',' << csvField(emotionName(d.truth->emotion)) << ','
          << csvField(gestureName(d.truth->gesture)) << ','
          << verdictName(emotionVerdict(*s.model, d.emotion, d.truth->emotion)) << ','
          << verdictName(gestureVerdict(*s.model, d.gesture, d.truth->gesture));
    else
      csv << ",,,,";
    csv << '\n';
  }
  try {
    io::writeFileAtomically(path, csv.str());
    return "saved " + std::to_string(s.decisions.size()) + " decisions to " + path;
  } catch (const std::exception& e) {
    return std::string("could not save the session: ") + e.what();
  }
}

LivePanel::LivePanel() = default;
LivePanel::~LivePanel() {
  stop();
}

void LivePanel::start(std::shared_ptr<const LiveModel> model, const std::string& address) {
  stop();
  model_ = std::move(model);
  session_ = std::make_unique<LiveSession>(model_, address);
  stopped_.reset();
}

void LivePanel::stop() {
  if (!session_) return;
  session_->stop();
  auto last = session_->snapshot();
  session_.reset();  // joins the worker: no snapshot follows
  if (last) {
    auto review = std::make_shared<views::LiveSnapshot>(*last);
    review->status = "stopped; the session stays on screen for review";
    review->ended = true;
    stopped_ = std::move(review);
  }
}

std::shared_ptr<const views::LiveSnapshot> LivePanel::snapshot() const {
  return session_ ? session_->snapshot() : stopped_;
}

void LivePanel::poll() {
  using namespace std::chrono_literals;
  if (training_.valid() && training_.wait_for(0s) == std::future_status::ready) {
    try {
      model_ = training_.get();
      message_ = "trained: " + model_->description;
    } catch (const std::exception& e) {
      message_ = std::string("training failed: ") + e.what();
    }
  }
  if (earlyJob_.valid() && earlyJob_.wait_for(0s) == std::future_status::ready) {
    try {
      early_ = earlyJob_.get();
      message_ = "early recognition measured: the chart is on the right";
    } catch (const std::exception& e) {
      message_ = std::string("early recognition failed: ") + e.what();
    }
  }
}

void LivePanel::draw(const std::shared_ptr<const Study>& study, float scale) {
  poll();
  const bool busy = training_.valid() || earlyJob_.valid();
  ImGui::SetNextItemWidth(260 * scale);
  ImGui::InputText("model", modelPath_, sizeof modelPath_);
  ImGui::SameLine();
  if (ImGui::Button("Load")) {
    try {
      model_ = std::make_shared<const LiveModel>(io::loadLiveModel(modelPath_));
      message_ = "loaded: " + model_->description;
    } catch (const std::exception& e) {
      message_ = e.what();
    }
  }
  ImGui::SameLine();
  ImGui::BeginDisabled(!study || busy);
  if (ImGui::Button("Train on this study")) {
    std::shared_ptr<const Study> s = study;
    training_ = std::async(std::launch::async, [s] {
      LiveTrainOptions o;
      o.forest.trees = 200;
      return std::make_shared<const LiveModel>(trainLiveModel(*s, o));
    });
    message_ = "training the live model (200 trees)...";
  }
  ImGui::SameLine();
  if (ImGui::Button("How early can it tell?")) {
    std::shared_ptr<const Study> s = study;
    earlyJob_ = std::async(std::launch::async, [s] {
      EarlyRecognitionOptions o;
      o.forest.trees = 100;
      o.folds = 5;
      return std::make_shared<const EarlyRecognitionResult>(earlyRecognition(*s, o));
    });
    message_ = "measuring early recognition (5-fold CV, 100 trees)...";
  }
  ImGui::EndDisabled();
  ImGui::SetNextItemWidth(260 * scale);
  ImGui::InputText("listen", address_, sizeof address_);
  ImGui::SameLine();
  if (!session_) {
    ImGui::BeginDisabled(!model_);
    if (ImGui::Button("Start")) {
      try {
        start(model_, address_);
        message_.clear();
      } catch (const std::exception& e) {
        message_ = e.what();
      }
    }
    ImGui::EndDisabled();
  } else if (ImGui::Button("Stop")) {
    stop();
  }
  if (stopped_ && !session_) {
    ImGui::SameLine();
    if (ImGui::Button("Save session")) message_ = saveSession(*stopped_, "touchaffect-live.csv");
  }
  if (!message_.empty()) {
    ImGui::SameLine();
    ImGui::TextUnformatted(message_.c_str());
  }
  ImGui::Separator();
  const auto snap = snapshot();
  view_.draw(snap.get(), early_.get(), scale);
}

}  // namespace ta::app
