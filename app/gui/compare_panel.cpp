#include "app/gui/compare_panel.hpp"

#include <imgui.h>

#include <algorithm>
#include <chrono>

#include "core/error.hpp"
#include "core/progress.hpp"
#include "views/chart.hpp"
#include "views/style.hpp"

namespace ta::app {

ComparePanel::ComparePanel() = default;

ComparePanel::~ComparePanel() {
  cancel();
  wait();
}

void ComparePanel::wait() {
  job_.wait();
}

void ComparePanel::cancel() {
  job_.cancel();
}

double ComparePanel::fraction() {
  if (!job_.progress()) return 0;
  const Progress& p = *job_.progress();
  const int stages = p.stages.load(), stage = p.stage.load();
  if (stages <= 0 || stage <= 0) return 0;
  // At a learner's start every split of the ones before has advanced: the count then is where
  // this learner's splits begin.
  if (stage != seenStage_) {
    seenStage_ = stage;
    stageBase_ = p.done.load();
  }
  const int64_t total = p.total.load() - stageBase_, done = p.done.load() - stageBase_;
  const double inStage = total > 0 ? std::clamp(double(done) / double(total), 0.0, 1.0) : 0.0;
  return running() ? (stage - 1 + inStage) / double(stages) : 1.0;
}

std::string ComparePanel::stage() const {
  const Progress* p = job_.progress();
  if (!p || p->stage.load() <= 0) return "starting";
  return std::to_string(p->stage.load()) + "/" + std::to_string(p->stages.load()) + " " +
         p->stageName.load();
}

std::shared_ptr<const views::CompareSnapshot> ComparePanel::result() const {
  std::lock_guard lock(mutex_);
  return result_;
}

void ComparePanel::show(std::shared_ptr<const views::CompareSnapshot> snapshot) {
  std::lock_guard lock(mutex_);
  result_ = std::move(snapshot);
}

std::string ComparePanel::message() const {
  return job_.message();
}

void ComparePanel::start(std::shared_ptr<const Study> study,
                         std::shared_ptr<const FeatureMatrix> features,
                         const AnalysisOptions& options) {
  if (running() || !study) return;
  wait();
  seenStage_ = 0;
  stageBase_ = 0;
  job_.start([this, study = std::move(study), features = std::move(features), options,
              settings = settings_](Progress& progress) {
    run(*study, features, options, settings, progress);
  });
}

void ComparePanel::run(const Study& study, std::shared_ptr<const FeatureMatrix> features,
                       const AnalysisOptions& options, const Settings& settings,
                       Progress& progress) {
  const auto started = std::chrono::steady_clock::now();
  if (!features)
    features = std::make_shared<const FeatureMatrix>(extractFeatures(study, options.features));
  const CompareProblem p = compareProblem(study, *features, !settings.gesture, study.name);
  CompareOptions o;
  o.cv = pooledProtocol(options);  // the analysis' own folds
  o.cv.learner = LearnerChoice{};
  o.cv.learner.tune = settings.tune;
  o.learners = settings.learners;
  o.losses = p.losses;
  o.seed = options.seed;
  if (const std::string why = protocolUnavailable(p.participants, o.cv); !why.empty())
    throw InputError(study.name, why);
  auto snapshot = std::make_shared<views::CompareSnapshot>();
  snapshot->comparison = compareLearners(p.x, p.labels, p.classes, p.participants, o, &progress);
  snapshot->study = study.name;
  snapshot->label = settings.gesture ? "gestures" : "emotions";
  snapshot->protocol = protocolName(o.cv);
  snapshot->samples = int(p.labels.size());
  snapshot->tuned = settings.tune;
  snapshot->seconds = secondsSince(started);
  std::lock_guard lock(mutex_);
  result_ = std::move(snapshot);
}

void ComparePanel::drawControls(const std::shared_ptr<const Study>& study,
                                const std::shared_ptr<const Analysis>& analysis,
                                const AnalysisOptions& options, float scale) {
  ImGui::TextUnformatted("Learners:");
  for (LearnerKind kind : allLearners()) {
    ImGui::SameLine();
    auto& chosen = settings_.learners;
    bool on = std::find(chosen.begin(), chosen.end(), kind) != chosen.end();
    ImGui::BeginDisabled(kind == LearnerKind::Forest || running());  // the reference stays
    if (ImGui::Checkbox(learnerName(kind), &on)) {
      chosen.clear();
      for (LearnerKind k : allLearners())
        if (k == kind ? on
                      : std::find(settings_.learners.begin(), settings_.learners.end(), k) !=
                            settings_.learners.end())
          chosen.push_back(k);
    }
    ImGui::EndDisabled();
  }
  ImGui::BeginDisabled(running());
  ImGui::Checkbox("Tune by inner CV (slower)", &settings_.tune);
  ImGui::SameLine();
  ImGui::BeginDisabled(!study || study->gestures.empty());
  ImGui::Checkbox("Gestures", &settings_.gesture);
  ImGui::EndDisabled();
  ImGui::EndDisabled();
  ImGui::SameLine();
  if (running()) {
    if (ImGui::Button("Cancel")) cancel();
    ImGui::SameLine();
    ImGui::ProgressBar(float(fraction()), ImVec2(180 * scale, 0), stage().c_str());
  } else {
    ImGui::BeginDisabled(!study);
    if (ImGui::Button("Compare")) {
      std::shared_ptr<const FeatureMatrix> features;
      if (analysis && analysis->trialFeatures &&
          analysis->trialFeatures->rows() == Eigen::Index(study->trials.size()))
        features = analysis->trialFeatures;
      start(study, features, analysis ? analysis->options : options);
    }
    ImGui::EndDisabled();
  }
  const std::string m = message();
  if (!m.empty()) {
    ImGui::SameLine();
    ImGui::PushStyleColor(ImGuiCol_Text, views::toVec4(views::palette::muted));
    ImGui::TextUnformatted(m.c_str());
    ImGui::PopStyleColor();
  }
}

void ComparePanel::draw(const std::shared_ptr<const Study>& study,
                        const std::shared_ptr<const Analysis>& analysis,
                        const AnalysisOptions& options, float scale) {
  drawControls(study, analysis, options, scale);
  ImGui::Separator();
  if (const auto r = result()) {
    views::drawComparison(*r, scale);
  } else if (!running()) {
    ImGui::TextWrapped(
        "Every chosen learner through the same cross-validation folds as the analysis: accuracy, "
        "macro-F1 and the expected losses with 95%% intervals over participants, a paired test "
        "against the forest, and the times. Press Compare.");
  }
}

}  // namespace ta::app
