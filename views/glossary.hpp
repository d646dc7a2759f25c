#pragma once
// One name and one sentence for each term the views show (losses, mtry, CV modes), so the
// sidebar, the Loss tab and the tooltips say the same thing.
#include <string>

namespace ta::views {

// "LE2" -> "L_E²"; an unknown key (a user's loss) is returned as it is.
std::string lossLabel(const std::string& key);
// One sentence: what the loss charges for a decision.
const char* lossExplanation(const std::string& key);
// Hover text for the control just drawn (ImGui::IsItemHovered), when `text` is not empty.
void explainLastItem(const char* text);

extern const char* const kMtryExplanation;
extern const char* const kFoldsExplanation;
extern const char* const kIndividualExplanation;
extern const char* const kDecisionExplanation;

}  // namespace ta::views
