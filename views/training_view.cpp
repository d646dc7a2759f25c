#include "views/training_view.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/error.hpp"
#include "views/chart.hpp"
#include "views/glossary.hpp"
#include "views/style.hpp"

namespace ta::views {
namespace {
const char* kSubsets[] = {"all", "positive-valence", "negative-valence", "high-arousal",
                          "low-arousal"};
const char* kLosses[] = {"LD", "LE", "LE2", "LC", "LV", "LA"};
const ImVec4 kError(0.75f, 0.15f, 0.12f, 1);
const ImVec4 kWarning(0.70f, 0.42f, 0.02f, 1);

void boldHeading(const char* text) {
  ImGui::PushFont(fonts().bold);
  ImGui::TextUnformatted(text);
  ImGui::PopFont();
}

// The progress bar's position and label: what is running, or how the last run ended.
void progressText(const ViewContext& ctx, float& fraction, char* overlay, size_t size) {
  const TrainingStatus& st = ctx.training;
  if (st.running && st.stageCount > 0) {
    fraction = float(st.fraction);
    if (st.stageTreesTotal > 0)
      std::snprintf(overlay, size, "%d/%d %s: %lld/%lld trees, %.1f s", st.stageIndex,
                    st.stageCount, st.stage.c_str(), static_cast<long long>(st.stageTreesDone),
                    static_cast<long long>(st.stageTreesTotal), st.elapsedSeconds);
    else
      std::snprintf(overlay, size, "%d/%d %s, %.1f s", st.stageIndex, st.stageCount,
                    st.stage.c_str(), st.elapsedSeconds);
  } else if (st.running) {
    fraction = float(st.fraction);
    std::snprintf(overlay, size, "starting, %.1f s", st.elapsedSeconds);
  } else if (st.cancelled) {
    fraction = float(st.cancelledAt);
    std::snprintf(overlay, size, "cancelled at %.0f%%", 100 * st.cancelledAt);
  } else if (ctx.analysis) {
    fraction = 1;
    if (ctx.preview)
      std::snprintf(overlay, size, "preview done (%d trees)", ctx.analysis->options.forest.trees);
    else
      std::snprintf(overlay, size, "done");
  } else {
    fraction = 0;
    std::snprintf(overlay, size, "idle");
  }
}

}  // namespace

bool TrainingView::resultsDiffer(const AnalysisOptions& a, const AnalysisOptions& b) {
  return a.learner.kind != b.learner.kind || a.learner.tune != b.learner.tune ||
         a.forest.trees != b.forest.trees || a.forest.mtry != b.forest.mtry ||
         a.forest.seed != b.forest.seed || a.folds != b.folds || a.individual != b.individual ||
         a.gestures != b.gestures || a.subset.name != b.subset.name || a.protocol != b.protocol ||
         a.testParticipants != b.testParticipants || a.decision.rule != b.decision.rule ||
         (a.decision.rule == DecisionRule::MinimumExpectedLoss &&
          a.decision.lossKey != b.decision.lossKey);
}

void TrainingView::draw(const ViewContext& ctx) {
  if (!initialised_) {
    draft_ = ctx.ui->options;
    initialised_ = true;
    for (int i = 0; i < 5; ++i)
      if (draft_.subset.name == kSubsets[i]) subset_ = i;
  }
  draft_.decision.lossKey = ctx.ui->lossKey;  // one selection with the Loss tab
  const Study* study = ctx.study.get();
  ImGui::PushFont(fonts().title);
  ImGui::TextUnformatted(study ? study->name.c_str() : "no study");
  ImGui::PopFont();
  if (!study) {
    ImGui::PushStyleColor(ImGuiCol_Text, kError);
    ImGui::TextWrapped("%s", ctx.studyError.c_str());
    ImGui::PopStyleColor();
    return;
  }
  drawStudySummary(*study);
  drawLearnerSettings(ctx);
  drawEvaluationSettings(ctx);
  drawRetrainControls(ctx);
  drawProgress(ctx);
  ImGui::Separator();
  if (!ctx.analysis) {
    stale_ = false;
    ImGui::TextDisabled("No results yet.");
    noteMessage("No results yet.");
    return;
  }
  drawResults(ctx, *ctx.analysis);
  drawConfusedGestures(*ctx.analysis);
}

void TrainingView::drawStudySummary(const Study& study) {
  ImGui::PushStyleColor(ImGuiCol_Text, toVec4(palette::muted));
  ImGui::TextWrapped(
      "%zu trials, %zu participants, %d pressure channels%s, %zu emotions, %zu "
      "gestures",
      study.trials.size(), study.participants.size(), study.layout.channelCount(),
      study.layout.hasAccelerometer ? " + accelerometer" : "", study.emotions.size(),
      study.gestures.size());
  ImGui::PopStyleColor();
  ImGui::Separator();
}

// The learner menu (docs/learners.md): choosing one retrains with it in the background.
void TrainingView::drawLearnerSettings(const ViewContext& ctx) {
  boldHeading("Learner");
  const float w = ImGui::GetContentRegionAvail().x * 0.48f;
  ImGui::SetNextItemWidth(w);
  if (ImGui::BeginCombo("learner", learnerTitle(draft_.learner.kind))) {
    for (LearnerKind kind : allLearners())
      if (ImGui::Selectable(learnerTitle(kind), kind == draft_.learner.kind) &&
          kind != draft_.learner.kind) {
        draft_.learner.kind = kind;
        retrain(ctx);
      }
    ImGui::EndCombo();
  }
  explainLastItem(
      "The recogniser behind every analysis: our Random Forest or XGBoost, an RBF SVM, "
      "logistic regression or k-nearest neighbours, all on the same folds and losses. "
      "Choosing one retrains.");
  if (!draft_.learner.isForest()) {
    ImGui::Checkbox("tune by inner CV", &draft_.learner.tune);
    explainLastItem(
        "Choose the learner's hyper-parameters by 3-fold cross-validation inside each "
        "training fold (slower); off: the libraries' defaults.");
  }
  ImGui::BeginDisabled(!draft_.learner.isForest());
  ImGui::SetNextItemWidth(w);
  ImGui::InputInt("trees", &draft_.forest.trees, 50, 100);
  explainLastItem("Trees in each forest; more trees give steadier probabilities and take longer.");
  draft_.forest.trees = std::clamp(draft_.forest.trees, 1, 5000);
  ImGui::SetNextItemWidth(w);
  ImGui::InputInt("mtry (0 = sqrt p)", &draft_.forest.mtry);
  explainLastItem(kMtryExplanation);
  draft_.forest.mtry = std::clamp(draft_.forest.mtry, 0, 1000);
  ImGui::EndDisabled();
  int seed = int(draft_.forest.seed);
  ImGui::SetNextItemWidth(w);
  if (ImGui::InputInt("seed", &seed)) {
    draft_.forest.seed = uint64_t(std::max(0, seed));
    draft_.seed = draft_.forest.seed;
  }
  explainLastItem(
      "The random seed of the folds and the trees: the same seed gives the same "
      "results.");
}

namespace {
// The participants a train/test split tests on: those whose trials carry the condition
// challenge_split=test (HAART's Touch Challenge split), else the last third.
std::vector<int> splitTestParticipants(const Study& study) {
  std::vector<int> test;
  for (const Trial& t : study.trials) {
    auto it = t.conditions.find("challenge_split");
    if (it != t.conditions.end() && it->second == "test" &&
        std::find(test.begin(), test.end(), t.participant) == test.end())
      test.push_back(t.participant);
  }
  if (test.empty())
    for (int p = int(study.participants.size()) * 2 / 3; p < int(study.participants.size()); ++p)
      test.push_back(p);
  std::sort(test.begin(), test.end());
  return test;
}
}  // namespace

void TrainingView::drawProtocolChoice(const Study& study) {
  const float w = ImGui::GetContentRegionAvail().x * 0.48f;
  static const char* modes[] = {"pooled k-fold", "leave one participant out", "train/test split"};
  static const char* tips[] = {
      kFoldsExplanation,
      "Leave-one-participant-out: each participant's trials are predicted by a forest trained "
      "on every other participant, so the recogniser is tested on people it has never seen.",
      "Train/test split: one forest trained on the training participants, tested on the "
      "others (HAART: the Touch Challenge split from the trials' challenge_split condition; "
      "otherwise the last third of the participants)."};
  int mode = draft_.protocol == CvMode::LeaveOneParticipantOut ? 1
             : draft_.protocol == CvMode::HeldOutParticipants  ? 2
                                                               : 0;
  ImGui::SetNextItemWidth(w);
  if (ImGui::BeginCombo("CV mode", modes[mode])) {
    for (int i = 0; i < 3; ++i) {
      if (ImGui::Selectable(modes[i], i == mode)) mode = i;
      explainLastItem(tips[i]);
    }
    ImGui::EndCombo();
  }
  explainLastItem(tips[mode]);
  draft_.protocol = mode == 1   ? CvMode::LeaveOneParticipantOut
                    : mode == 2 ? CvMode::HeldOutParticipants
                                : CvMode::Pooled;
  draft_.testParticipants = mode == 2 ? splitTestParticipants(study) : std::vector<int>{};
  if (mode == 2) {
    std::string names;
    for (int p : draft_.testParticipants)
      names += (names.empty() ? "" : ", ") + study.participants[size_t(p)];
    ImGui::TextDisabled("test: %s", names.c_str());
  }
}

void TrainingView::drawEvaluationSettings(const ViewContext& ctx) {
  boldHeading("Evaluation");
  const float w = ImGui::GetContentRegionAvail().x * 0.48f;
  const bool emotions = !ctx.study->emotions.empty();
  drawProtocolChoice(*ctx.study);
  ImGui::BeginDisabled(draft_.protocol != CvMode::Pooled && !(emotions && draft_.individual));
  ImGui::SetNextItemWidth(w);
  ImGui::SliderInt("CV folds", &draft_.folds, 2, 20);
  ImGui::EndDisabled();
  explainLastItem(kFoldsExplanation);
  // A study without emotions (HAART) has gestures only: none of the affect settings apply.
  if (!emotions) return;
  ImGui::Checkbox("individual participants", &draft_.individual);
  explainLastItem(kIndividualExplanation);
  ImGui::Checkbox("gesture recogniser (fusion)", &draft_.gestures);
  explainLastItem(
      "Also cross-validate a gesture forest on the same folds: the Fusion tab "
      "combines it with the affect forest through the survey priors.");
  ImGui::SetNextItemWidth(w);
  if (ImGui::Combo("emotions", &subset_, kSubsets, IM_ARRAYSIZE(kSubsets))) subsetError_.clear();
  explainLastItem("Analyse all nine emotions or only a half of the affect grid.");
  int rule = int(draft_.decision.rule);
  ImGui::SetNextItemWidth(w);
  static const char* rules[] = {"argmax", "min expected loss"};
  ImGui::Combo("decision", &rule, rules, 2);
  explainLastItem(kDecisionExplanation);
  draft_.decision.rule = DecisionRule(rule);
  int loss = 0;
  for (int i = 0; i < 6; ++i)
    if (draft_.decision.lossKey == kLosses[i]) loss = i;
  ImGui::BeginDisabled(draft_.decision.rule == DecisionRule::Argmax);
  ImGui::SetNextItemWidth(w);
  if (ImGui::BeginCombo("loss", lossLabel(kLosses[loss]).c_str())) {
    for (int i = 0; i < 6; ++i) {
      if (ImGui::Selectable(lossLabel(kLosses[i]).c_str(), i == loss))
        ctx.commands->push(SelectLossCommand{kLosses[i]});
      explainLastItem(lossExplanation(kLosses[i]));
    }
    ImGui::EndCombo();
  }
  ImGui::EndDisabled();
  explainLastItem(lossExplanation(kLosses[loss]));
}

void TrainingView::drawRetrainControls(const ViewContext& ctx) {
  ImGui::Spacing();
  const TrainingStatus& st = ctx.training;
  const float w = ImGui::GetContentRegionAvail().x * 0.48f;
  ImGui::PushStyleColor(ImGuiCol_Button, ImVec4(0.16f, 0.45f, 0.72f, 1));
  ImGui::PushStyleColor(ImGuiCol_ButtonHovered, ImVec4(0.22f, 0.53f, 0.80f, 1));
  ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1, 1, 1, 1));
  const bool retrain = ImGui::Button(st.running ? "Restart" : "Retrain", ImVec2(w, 0));
  ImGui::PopStyleColor(3);
  explainLastItem("Train and evaluate with these settings (R).");
  if (retrain) this->retrain(ctx);
  ImGui::SameLine();
  ImGui::BeginDisabled(!st.running);
  if (ImGui::Button("Cancel", ImVec2(-1, 0))) ctx.commands->push(CancelTrainingCommand{});
  ImGui::EndDisabled();
  explainLastItem("Stop the running training (Esc); the results on screen stay.");
  if (!subsetError_.empty()) ImGui::TextColored(kError, "%s", subsetError_.c_str());
}

void TrainingView::retrain(const ViewContext& ctx) {
  if (!initialised_ || !ctx.study) return;
  AnalysisOptions options = draft_;
  try {
    options.subset =
        subset_ == 0 ? EmotionSubset{} : parseEmotionSubset(kSubsets[subset_], ctx.study->emotions);
    options.subset.name = kSubsets[subset_];
    subsetError_.clear();
    ctx.commands->push(RetrainCommand{options});
  } catch (const std::exception& e) {
    subsetError_ = e.what();
  }
}

void TrainingView::drawProgress(const ViewContext& ctx) {
  const TrainingStatus& st = ctx.training;
  char overlay[128];
  float fraction = 0;
  progressText(ctx, fraction, overlay, sizeof overlay);
  ImGui::ProgressBar(fraction, ImVec2(-1, 0), overlay);
  noteMessage(overlay);
  if (!st.message.empty()) {
    ImGui::PushStyleColor(ImGuiCol_Text, st.failed ? kError : toVec4(palette::muted));
    ImGui::TextWrapped("%s", st.message.c_str());
    ImGui::PopStyleColor();
    noteMessage(st.message);
  }
}

void TrainingView::drawResults(const ViewContext& ctx, const Analysis& a) {
  const AnalysisOptions& o = a.options;
  AnalysisOptions drawn = draft_;
  drawn.subset.name = subset_ == 0 && o.subset.name.empty() ? "" : kSubsets[subset_];
  stale_ = resultsDiffer(drawn, o);
  boldHeading(ctx.preview ? "Results (preview)" : "Results");
  if (ctx.preview) {
    ImGui::PushStyleColor(ImGuiCol_Text, kWarning);
    ImGui::TextWrapped("A quick %d-tree preview; the %d-tree analysis replaces it when done.",
                       o.forest.trees, ctx.ui->options.forest.trees);
    ImGui::PopStyleColor();
    noteMessage("preview");
  }
  if (stale_) {
    ImGui::PushStyleColor(ImGuiCol_Text, kWarning);
    ImGui::TextWrapped(
        "Settings changed: the results below are from the previous settings "
        "until you Retrain.");
    ImGui::PopStyleColor();
    noteMessage("stale");
  }
  ImGui::PushStyleColor(ImGuiCol_Text, toVec4(palette::muted));
  ImGui::TextWrapped("%d trees, %d-fold CV, seed %llu%s%s; %.1f s", o.forest.trees, o.folds,
                     static_cast<unsigned long long>(o.forest.seed),
                     a.subsetName.empty() ? "" : ", emotions: ", a.subsetName.c_str(),
                     a.timings.total);
  ImGui::PopStyleColor();
  if (!ImGui::BeginTable("headline", 3, ImGuiTableFlags_RowBg | ImGuiTableFlags_BordersInnerH))
    return;
  ImGui::TableSetupColumn("recogniser", ImGuiTableColumnFlags_WidthStretch, 2.2f);
  ImGui::TableSetupColumn("accuracy", ImGuiTableColumnFlags_WidthFixed);
  ImGui::TableSetupColumn("chance", ImGuiTableColumnFlags_WidthFixed);
  ImGui::TableHeadersRow();
  auto row = [](const char* name, double accuracy, double chance) {
    ImGui::TableNextRow();
    ImGui::TableNextColumn();
    ImGui::TextUnformatted(name);
    ImGui::TableNextColumn();
    ImGui::Text("%.1f%%", 100 * accuracy);
    ImGui::TableNextColumn();
    if (chance > 0) ImGui::Text("%.1f%%", 100 * chance);
  };
  auto chance = [](const CvResult& cv) {
    return 1.0 / double(std::max<size_t>(1, cv.classes.size()));
  };
  if (a.affectPooled) row("affect, pooled", a.affectPooled->accuracy, chance(*a.affectPooled));
  if (a.affectIndividual)
    row("affect, individual", a.affectIndividual->accuracy, chance(*a.affectIndividual));
  if (a.gesturePooled) row("gesture, pooled", a.gesturePooled->accuracy, chance(*a.gesturePooled));
  if (a.sweep) {
    char name[48];
    std::snprintf(name, sizeof name, "fused, alpha %.1f", a.sweep->bestAlphaRecogniser);
    row(name, a.sweep->bestAccuracyRecogniser, 0);
  }
  if (a.grid && o.decision.rule == DecisionRule::MinimumExpectedLoss) {
    const std::string name = "min loss " + lossLabel(o.decision.lossKey);
    row(name.c_str(), a.grid->chosen.accuracy, 0);
  }
  ImGui::EndTable();
  if (!a.affectPooled) ImGui::TextWrapped("Affect: %s", a.affectAbsentReason.c_str());
  if (!a.affectIndividualAbsentReason.empty())
    ImGui::TextWrapped("Affect, individual: %s", a.affectIndividualAbsentReason.c_str());
}

// Sorted by count (the analysis' order); the count comes first so the list reads sorted.
void TrainingView::drawConfusedGestures(const Analysis& a) {
  if (a.topGestureConfusions.empty()) return;
  boldHeading("Most confused gestures");
  ImGui::PushFont(fonts().small);
  ImGui::TextDisabled("trials, true -> decided (share of the true gesture)");
  const size_t shown = std::min<size_t>(5, a.topGestureConfusions.size());
  for (size_t i = 0; i < shown; ++i) {
    const GestureConfusion& g = a.topGestureConfusions[i];
    if (g.truth < 0 || g.decided < 0) continue;
    ImGui::Text("%3.0f  %s -> %s  (%.0f%%)", g.count, a.gestureLabels[g.truth].c_str(),
                a.gestureLabels[g.decided].c_str(), 100 * g.fractionOfTruth);
  }
  ImGui::PopFont();
}

}  // namespace ta::views
