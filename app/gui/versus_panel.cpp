#include "app/gui/versus_panel.hpp"

#include <imgui.h>

#include <algorithm>
#include <chrono>

#include "core/error.hpp"
#include "core/progress.hpp"
#include "views/chart.hpp"
#include "views/style.hpp"
#include "views/training_view.hpp"

namespace ta::app {
namespace {

// The subset presets offered beside the checkboxes (parseEmotionSubset's names).
constexpr const char* kPresets[] = {"positive-valence", "negative-valence", "high-arousal",
                                    "low-arousal"};

// The base's pooled accuracy with its interval as the analysis has it (only the estimate when
// it ran without bootstrap resamples), named as the comparison names it.
NamedInterval baseInterval(const Analysis& a, const std::string& key, const std::string& name) {
  NamedInterval n{key, name + " pooled", {}};
  if (const Interval* i = a.significance.find(key)) {
    n.interval = *i;
  } else {
    const CvResult& r = key == "affect_pooled" ? *a.affectPooled : *a.gesturePooled;
    n.interval.estimate = r.accuracy;
  }
  return n;
}

// "positive-valence" when the chosen emotions are a preset's, else their codes ("e1,e3").
std::string subsetSpec(const Study& study, const std::vector<bool>& chosen) {
  std::vector<int> picked;
  std::string codes;
  for (size_t e = 0; e < chosen.size(); ++e)
    if (chosen[e]) {
      picked.push_back(int(e));
      codes += (codes.empty() ? "" : ",") + study.emotions[e].code;
    }
  for (const char* preset : kPresets) {
    try {
      if (parseEmotionSubset(preset, study.emotions).emotions == picked) return preset;
    } catch (const InputError&) {  // a study whose emotions have no such preset
    }
  }
  return codes;
}

}  // namespace

std::shared_ptr<const views::VersusSnapshot> runVersus(const Study& study, const Analysis& a,
                                                       const VersusRequest& request,
                                                       Progress* progress) {
  const auto started = std::chrono::steady_clock::now();
  SignificanceOptions options = a.options.significance;
  options.versusSubset = request.subset;
  options.versusLearner = request.learner;
  if (progress)  // the plan the report makes for these runs: one pooled CV each
    progress->addTotal(int64_t(versusRuns(options)) * a.options.folds * a.options.forest.trees);
  Significance s;
  s.options = options;
  std::vector<VersusPairs> pairs;
  addVersusRuns(study, a, options, s, progress, &pairs);
  if (s.intervals.empty() || s.comparisons.empty())
    throw InputError(study.name, "nothing to compare: choose a subset or a learner");
  auto snapshot = std::make_shared<views::VersusSnapshot>();
  snapshot->other = s.intervals.front();
  const std::string otherName =
      snapshot->other.name.substr(0, snapshot->other.name.size() - std::string(" pooled").size());
  const std::string& title = s.comparisons.front().name;
  const std::string baseName = title.substr(std::min(title.size(), otherName.size() + 4));
  const bool affect = request.subset || a.affectPooled.has_value();
  snapshot->base = baseInterval(a, affect ? "affect_pooled" : "gesture_pooled", baseName);
  snapshot->title = title;
  snapshot->subset = request.subset;
  snapshot->learner = request.learner;
  snapshot->comparisons = std::move(s.comparisons);
  snapshot->pairs = std::move(pairs);
  snapshot->participants = study.participants;
  snapshot->options = a.options;
  snapshot->resamples = options.bootstrap.resamples;
  snapshot->seconds = secondsSince(started);
  return snapshot;
}

VersusPanel::VersusPanel() = default;

void VersusPanel::noteControl(const std::string& name) {
  const ImVec2 a = ImGui::GetItemRectMin(), b = ImGui::GetItemRectMax();
  controls_[name] = ImVec2(0.5f * (a.x + b.x), 0.5f * (a.y + b.y));
}

std::optional<ImVec2> VersusPanel::controlAt(const std::string& name) const {
  const auto it = controls_.find(name);
  if (it == controls_.end()) return std::nullopt;
  return it->second;
}

VersusPanel::~VersusPanel() {
  cancel();
  wait();
}

void VersusPanel::start(std::shared_ptr<const Study> study,
                        std::shared_ptr<const Analysis> analysis, VersusRequest request) {
  if (running() || !study || !analysis) return;
  {
    std::lock_guard lock(mutex_);  // a new run replaces what was shown
    result_.reset();
  }
  open_ = true;
  job_.start([this, study, analysis, request = std::move(request)](Progress& progress) {
    auto snapshot = runVersus(*study, *analysis, request, &progress);
    std::lock_guard lock(mutex_);
    result_ = std::move(snapshot);
    resultStudy_ = study;
  });
}

void VersusPanel::wait() {
  job_.wait();
}

void VersusPanel::cancel() {
  job_.cancel();
}

double VersusPanel::fraction() const {
  const Progress* p = job_.progress();
  if (!p) return 0;
  if (!running()) return 1;
  return std::clamp(p->fraction(), 0.0, 1.0);
}

std::shared_ptr<const views::VersusSnapshot> VersusPanel::result() const {
  std::lock_guard lock(mutex_);
  return result_;
}

void VersusPanel::show(std::shared_ptr<const views::VersusSnapshot> snapshot,
                       std::shared_ptr<const Study> study) {
  std::lock_guard lock(mutex_);
  result_ = std::move(snapshot);
  resultStudy_ = std::move(study);
  open_ = result_ != nullptr;
  if (!result_) return;
  learnerMode_ = result_->learner.has_value();  // the controls say what is shown
  if (result_->learner) {
    const auto& kinds = allLearners();
    learner_ = int(std::find(kinds.begin(), kinds.end(), result_->learner->kind) - kinds.begin());
  }
  if (result_->subset) {
    const auto shownOn = resultStudy_.lock();
    chosen_.assign(shownOn ? shownOn->emotions.size() : 0, false);
    for (int e : result_->subset->emotions)
      if (size_t(e) < chosen_.size()) chosen_[size_t(e)] = true;
  }
}

std::string VersusPanel::message() const {
  return job_.message();
}

bool VersusPanel::stale(const views::ViewContext& ctx) const {
  std::lock_guard lock(mutex_);
  if (!result_) return false;
  if (!ctx.analysis || resultStudy_.lock() != ctx.study) return true;
  return ctx.stale || views::TrainingView::resultsDiffer(result_->options, ctx.analysis->options);
}

std::optional<VersusRequest> VersusPanel::chosenRequest(const Study& study,
                                                        std::string& why) const {
  VersusRequest r;
  if (learnerMode_) {
    r.learner = LearnerChoice{};
    r.learner->kind = allLearners()[size_t(learner_)];
    return r;
  }
  if (study.emotions.empty()) {
    why = "the study has no emotion labels";
    return std::nullopt;
  }
  const auto count = std::count(chosen_.begin(), chosen_.end(), true);
  if (count == 0 || count == int64_t(study.emotions.size())) {
    why = "choose some of the emotions (not all)";
    return std::nullopt;
  }
  try {
    r.subset = parseEmotionSubset(subsetSpec(study, chosen_), study.emotions);
  } catch (const std::exception& e) {
    why = e.what();
    return std::nullopt;
  }
  return r;
}

// The preset buttons, then a checkbox per emotion: on the 3x3 affect grid (arousal high to low
// by row, valence negative to positive by column) when the study's emotions are on it, else in
// the study's order.
void VersusPanel::drawSubsetChoice(const Study& study) {
  chosen_.resize(study.emotions.size(), false);
  for (const char* preset : kPresets) {
    EmotionSubset s;
    try {
      s = parseEmotionSubset(preset, study.emotions);
    } catch (const InputError&) {
      continue;
    }
    if (preset != kPresets[0]) ImGui::SameLine();
    if (ImGui::SmallButton(s.name.c_str())) {
      chosen_.assign(study.emotions.size(), false);
      for (int e : s.emotions)
        chosen_[size_t(e)] = true;
    }
    noteControl(s.name);
  }
  const auto box = [&](size_t e) {
    bool on = chosen_[e];
    const std::string label = study.emotions[e].code + " " + study.emotions[e].name;
    if (ImGui::Checkbox(label.c_str(), &on)) chosen_[e] = on;
  };
  if (study.emotionsOnAffectGrid &&
      ImGui::BeginTable("versus_grid", 3, ImGuiTableFlags_SizingFixedFit)) {
    for (int arousal = 1; arousal >= -1; --arousal) {
      ImGui::TableNextRow();
      for (int valence = -1; valence <= 1; ++valence) {
        ImGui::TableSetColumnIndex(valence + 1);
        for (size_t e = 0; e < study.emotions.size(); ++e)
          if (study.emotions[e].arousal == arousal && study.emotions[e].valence == valence) box(e);
      }
    }
    ImGui::EndTable();
  } else if (!study.emotionsOnAffectGrid) {
    for (size_t e = 0; e < study.emotions.size(); ++e) {
      if (e > 0) ImGui::SameLine();
      box(e);
    }
  }
}

void VersusPanel::drawRunControls(const views::ViewContext& ctx) {
  if (running()) {
    if (ImGui::Button("Cancel##versus")) cancel();
    noteControl("cancel");
    ImGui::SameLine();
    ImGui::ProgressBar(float(fraction()), ImVec2(220 * ctx.scale, 0), "second run");
    return;
  }
  std::string why = ctx.analysis ? "" : "no analysis yet";
  std::optional<VersusRequest> request;
  if (ctx.study && ctx.analysis) request = chosenRequest(*ctx.study, why);
  ImGui::BeginDisabled(!request);
  if (ImGui::Button("Run##versus")) start(ctx.study, ctx.analysis, *request);
  noteControl("run");
  ImGui::EndDisabled();
  if (!why.empty()) {
    ImGui::SameLine();
    ImGui::TextDisabled("%s", why.c_str());
  }
  if (const std::string m = message(); !m.empty()) {
    ImGui::SameLine();
    ImGui::PushStyleColor(ImGuiCol_Text, views::toVec4(views::palette::muted));
    ImGui::TextUnformatted(m.c_str());
    ImGui::PopStyleColor();
    views::noteMessage(m);
  }
}

void VersusPanel::drawControls(const views::ViewContext& ctx) {
  const Study* study = ctx.study.get();
  const bool emotions = study && !study->emotions.empty();
  if (!emotions) learnerMode_ = true;
  ImGui::BeginDisabled(running());
  ImGui::BeginDisabled(!emotions);
  if (ImGui::RadioButton("an emotion subset, retrained on its own trials", !learnerMode_))
    learnerMode_ = false;
  ImGui::EndDisabled();
  ImGui::SameLine();
  if (ImGui::RadioButton("a learner, on the same folds", learnerMode_)) learnerMode_ = true;
  if (learnerMode_) {
    ImGui::SetNextItemWidth(200 * ctx.scale);
    if (ImGui::BeginCombo("learner##versus", learnerTitle(allLearners()[size_t(learner_)]))) {
      for (size_t k = 0; k < allLearners().size(); ++k)
        if (ImGui::Selectable(learnerTitle(allLearners()[k]), int(k) == learner_))
          learner_ = int(k);
      ImGui::EndCombo();
    }
  } else if (study) {
    drawSubsetChoice(*study);
  }
  ImGui::EndDisabled();
  drawRunControls(ctx);
}

void VersusPanel::draw(const views::ViewContext& ctx) {
  controls_.clear();
  ImGui::SetNextItemOpen(open_);
  open_ = ImGui::CollapsingHeader("Compare... a subset or a learner against the analysis");
  noteControl("header");
  if (!open_) return;
  drawControls(ctx);
  if (const auto r = result()) {
    ImGui::Spacing();
    views::drawVersus(*r, stale(ctx), ctx.scale, 170 * ctx.scale);
  } else if (!running()) {
    ImGui::PushStyleColor(ImGuiCol_Text, views::toVec4(views::palette::muted));
    ImGui::TextWrapped(
        "One more cross-validation of the pooled recogniser, paired with the analysis over "
        "participants as `report --versus-subset` / `--versus-learner` does. Choose, then Run.");
    ImGui::PopStyleColor();
  }
  ImGui::Separator();
}

}  // namespace ta::app
