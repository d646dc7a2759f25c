#include "views/glossary.hpp"

#include <imgui.h>

namespace ta::views {

std::string lossLabel(const std::string& key) {
  if (key == "LD") return "L_D";
  if (key == "LE") return "L_E";
  if (key == "LE2") return "L_E\xc2\xb2";
  if (key == "LC") return "L_C";
  if (key == "LV") return "L_V";
  if (key == "LA") return "L_A";
  return key;
}

const char* lossExplanation(const std::string& key) {
  if (key == "LD") return "Discrete: every wrong emotion costs 1, a right one 0 (the error rate).";
  if (key == "LE")
    return "Euclidean: the distance between the true and the decided emotion on the 3x3 "
           "arousal-valence grid; a neighbour costs little, the opposite corner 1.";
  if (key == "LE2")
    return "Squared Euclidean: the squared grid distance; near misses cost even less, far "
           "misses as much.";
  if (key == "LC")
    return "Circumplex: the distance on Russell's circle, neutral at the centre and the other "
           "eight around it.";
  if (key == "LV") return "Valence: only the valence column counts; arousal errors are free.";
  if (key == "LA") return "Arousal: only the arousal row counts; valence errors are free.";
  return "A loss matrix given by the study.";
}

void explainLastItem(const char* text) {
  if (!text || !*text || !ImGui::IsItemHovered(ImGuiHoveredFlags_AllowWhenDisabled)) return;
  ImGui::BeginTooltip();
  ImGui::PushTextWrapPos(ImGui::GetFontSize() * 28);
  ImGui::TextUnformatted(text);
  ImGui::PopTextWrapPos();
  ImGui::EndTooltip();
}

const char* const kMtryExplanation =
    "mtry: how many of the features each split of a tree may choose from, drawn at random. "
    "0 = the square root of the number of features (the usual choice); larger values make the "
    "trees more alike.";
const char* const kFoldsExplanation =
    "Pooled k-fold cross-validation: the trials of all participants are split into k folds; "
    "each fold is predicted by a forest trained on the others, so every prediction is "
    "out-of-fold.";
const char* const kIndividualExplanation =
    "Individual participants: the same k-fold cross-validation within each participant's own "
    "trials, one forest per participant (the paper's 'individual' accuracy is their mean).";
const char* const kDecisionExplanation =
    "argmax decides the most probable emotion; minimum expected loss decides the emotion whose "
    "expected loss under the chosen loss is smallest, preferring near misses.";

}  // namespace ta::views
