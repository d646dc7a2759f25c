#include "views/training_view.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/error.hpp"
#include "views/chart.hpp"
#include "views/style.hpp"

namespace ta::views {
namespace {
const char* kSubsets[] = {"all", "positive-valence", "negative-valence", "high-arousal",
                          "low-arousal"};
const char* kLosses[] = {"LD", "LE", "LE2", "LC", "LV", "LA"};
}  // namespace

void TrainingView::draw(const ViewContext& ctx) {
  if (!initialised_) {
    draft_ = ctx.ui->options;
    initialised_ = true;
    for (int i = 0; i < 5; ++i)
      if (draft_.subset.name == kSubsets[i]) subset_ = i;
  }
  const Study* study = ctx.study.get();
  ImGui::PushFont(fonts().title);
  ImGui::TextUnformatted(study ? study->name.c_str() : "no study");
  ImGui::PopFont();
  if (!study) {
    ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(0.75f, 0.15f, 0.12f, 1));
    ImGui::TextWrapped("%s", ctx.studyError.c_str());
    ImGui::PopStyleColor();
    return;
  }
  ImGui::PushStyleColor(ImGuiCol_Text, toVec4(palette::muted));
  ImGui::TextWrapped(
      "%zu trials, %zu participants, %d pressure channels%s, %zu emotions, %zu "
      "gestures",
      study->trials.size(), study->participants.size(), study->layout.channelCount(),
      study->layout.hasAccelerometer ? " + accelerometer" : "", study->emotions.size(),
      study->gestures.size());
  ImGui::PopStyleColor();
  ImGui::Separator();

  ImGui::PushFont(fonts().bold);
  ImGui::TextUnformatted("Random forest");
  ImGui::PopFont();
  const float w = ImGui::GetContentRegionAvail().x * 0.48f;
  ImGui::SetNextItemWidth(w);
  ImGui::InputInt("trees", &draft_.forest.trees, 50, 100);
  draft_.forest.trees = std::clamp(draft_.forest.trees, 1, 5000);
  ImGui::SetNextItemWidth(w);
  ImGui::InputInt("mtry (0 = sqrt p)", &draft_.forest.mtry);
  draft_.forest.mtry = std::clamp(draft_.forest.mtry, 0, 1000);
  int seed = int(draft_.forest.seed);
  ImGui::SetNextItemWidth(w);
  if (ImGui::InputInt("seed", &seed)) {
    draft_.forest.seed = uint64_t(std::max(0, seed));
    draft_.seed = draft_.forest.seed;
  }

  ImGui::PushFont(fonts().bold);
  ImGui::TextUnformatted("Evaluation");
  ImGui::PopFont();
  ImGui::SetNextItemWidth(w);
  ImGui::SliderInt("CV folds", &draft_.folds, 2, 20);
  ImGui::Checkbox("individual participants", &draft_.individual);
  ImGui::Checkbox("gesture recogniser (fusion)", &draft_.gestures);
  ImGui::SetNextItemWidth(w);
  if (ImGui::Combo("emotions", &subset_, kSubsets, IM_ARRAYSIZE(kSubsets))) subsetError_.clear();
  int rule = int(draft_.decision.rule);
  ImGui::SetNextItemWidth(w);
  static const char* rules[] = {"argmax", "min expected loss"};
  ImGui::Combo("decision", &rule, rules, 2);
  draft_.decision.rule = DecisionRule(rule);
  int loss = 0;
  for (int i = 0; i < 6; ++i)
    if (draft_.decision.lossKey == kLosses[i]) loss = i;
  ImGui::BeginDisabled(draft_.decision.rule == DecisionRule::Argmax);
  ImGui::SetNextItemWidth(w);
  if (ImGui::Combo("loss", &loss, kLosses, 6)) draft_.decision.lossKey = kLosses[loss];
  ImGui::EndDisabled();

  ImGui::Spacing();
  const TrainingStatus& st = ctx.training;
  ImGui::PushStyleColor(ImGuiCol_Button, ImVec4(0.16f, 0.45f, 0.72f, 1));
  ImGui::PushStyleColor(ImGuiCol_ButtonHovered, ImVec4(0.22f, 0.53f, 0.80f, 1));
  ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1, 1, 1, 1));
  const bool retrain = ImGui::Button(st.running ? "Restart" : "Retrain", ImVec2(w, 0));
  ImGui::PopStyleColor(3);
  if (retrain) {
    AnalysisOptions options = draft_;
    try {
      options.subset =
          subset_ == 0 ? EmotionSubset{} : parseEmotionSubset(kSubsets[subset_], study->emotions);
      options.subset.name = kSubsets[subset_];
      subsetError_.clear();
      ctx.commands->push(RetrainCommand{options});
    } catch (const std::exception& e) {
      subsetError_ = e.what();
    }
  }
  ImGui::SameLine();
  ImGui::BeginDisabled(!st.running);
  if (ImGui::Button("Cancel", ImVec2(-1, 0))) ctx.commands->push(CancelTrainingCommand{});
  ImGui::EndDisabled();
  if (!subsetError_.empty())
    ImGui::TextColored(ImVec4(0.75f, 0.15f, 0.12f, 1), "%s", subsetError_.c_str());

  char overlay[96];
  if (st.running)
    std::snprintf(overlay, sizeof overlay, "%lld / %lld trees, %.1f s",
                  static_cast<long long>(st.treesDone), static_cast<long long>(st.treesTotal),
                  st.elapsedSeconds);
  else
    std::snprintf(overlay, sizeof overlay, "%s", ctx.analysis ? "done" : "idle");
  ImGui::ProgressBar(st.running ? float(st.fraction) : (ctx.analysis ? 1.0f : 0.0f), ImVec2(-1, 0),
                     overlay);
  if (!st.message.empty()) {
    ImGui::PushStyleColor(ImGuiCol_Text,
                          st.failed ? ImVec4(0.75f, 0.15f, 0.12f, 1) : toVec4(palette::muted));
    ImGui::TextWrapped("%s", st.message.c_str());
    ImGui::PopStyleColor();
    noteMessage(st.message);
  }

  ImGui::Separator();
  const Analysis* a = ctx.analysis.get();
  if (!a) {
    ImGui::TextDisabled("No results yet.");
    noteMessage("No results yet.");
    return;
  }
  ImGui::PushFont(fonts().bold);
  ImGui::TextUnformatted("Results");
  ImGui::PopFont();
  const AnalysisOptions& o = a->options;
  ImGui::PushStyleColor(ImGuiCol_Text, toVec4(palette::muted));
  ImGui::TextWrapped("%d trees, %d-fold CV, seed %llu%s%s; %.1f s", o.forest.trees, o.folds,
                     static_cast<unsigned long long>(o.forest.seed),
                     a->subsetName.empty() ? "" : ", emotions: ", a->subsetName.c_str(),
                     a->timings.total);
  ImGui::PopStyleColor();
  if (ImGui::BeginTable("headline", 3, ImGuiTableFlags_RowBg | ImGuiTableFlags_BordersInnerH)) {
    ImGui::TableSetupColumn("recogniser", ImGuiTableColumnFlags_WidthStretch, 2.2f);
    ImGui::TableSetupColumn("accuracy");
    ImGui::TableSetupColumn("chance");
    ImGui::TableHeadersRow();
    auto row = [](const char* name, const CvResult& cv) {
      ImGui::TableNextRow();
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(name);
      ImGui::TableNextColumn();
      ImGui::Text("%.1f%%", 100 * cv.accuracy);
      ImGui::TableNextColumn();
      ImGui::Text("%.1f%%", 100.0 / std::max<size_t>(1, cv.classes.size()));
    };
    if (a->affectPooled) row("affect, pooled", *a->affectPooled);
    if (a->affectIndividual) row("affect, individual", *a->affectIndividual);
    if (a->gesturePooled) row("gesture, pooled", *a->gesturePooled);
    if (a->sweep) {
      ImGui::TableNextRow();
      ImGui::TableNextColumn();
      ImGui::Text("fused, alpha %.1f", a->sweep->bestAlphaRecogniser);
      ImGui::TableNextColumn();
      ImGui::Text("%.1f%%", 100 * a->sweep->bestAccuracyRecogniser);
      ImGui::TableNextColumn();
    }
    if (a->grid && a->options.decision.rule == DecisionRule::MinimumExpectedLoss) {
      ImGui::TableNextRow();
      ImGui::TableNextColumn();
      ImGui::Text("min loss %s", a->options.decision.lossKey.c_str());
      ImGui::TableNextColumn();
      ImGui::Text("%.1f%%", 100 * a->grid->chosen.accuracy);
      ImGui::TableNextColumn();
    }
    ImGui::EndTable();
  }
  if (!a->affectPooled) ImGui::TextWrapped("Affect: %s", a->affectAbsentReason.c_str());
  if (!a->affectIndividualAbsentReason.empty())
    ImGui::TextWrapped("Affect, individual: %s", a->affectIndividualAbsentReason.c_str());
  if (!a->topGestureConfusions.empty()) {
    ImGui::PushFont(fonts().bold);
    ImGui::TextUnformatted("Most confused gestures");
    ImGui::PopFont();
    ImGui::PushFont(fonts().small);
    const size_t shown = std::min<size_t>(5, a->topGestureConfusions.size());
    for (size_t i = 0; i < shown; ++i) {
      const GestureConfusion& g = a->topGestureConfusions[i];
      if (g.truth < 0 || g.decided < 0) continue;
      ImGui::Text("%s -> %s  %.0f%%", a->gestureLabels[g.truth].c_str(),
                  a->gestureLabels[g.decided].c_str(), 100 * g.fractionOfTruth);
    }
    ImGui::PopFont();
  }
}

}  // namespace ta::views
