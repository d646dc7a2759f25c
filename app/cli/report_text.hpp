#pragma once
// Terminal rendering of the analysis: the paper's results section as plain text (80-120 columns,
// ASCII only so it survives logs and e-mail).
#include <string>

#include "core/evaluation/analysis.hpp"
#include "core/evaluation/losses.hpp"

namespace ta::app {

struct ReportTextOptions {
  int barWidth = 20;  // characters for a half-bar (near misses) or a full bar (fusion curve)
};

// printf into a string (at most 511 characters), for the report's lines.
std::string fmt(const char* format, ...) __attribute__((format(printf, 1, 2)));

std::string renderAnalysis(const Analysis& analysis, const ReportTextOptions& options = {});
std::string renderConfusionEvaluation(const ConfusionEvaluation& evaluation,
                                      const std::string& source,
                                      const ReportTextOptions& options = {});

// Pieces, reusable by other commands.
std::string renderLossTables(const std::vector<LossTable>& pooled,
                             const std::vector<LossTable>& individual,
                             const std::vector<Emotion>& emotions);
std::string renderConfusionGrid(const ConfusionGrid& grid, const std::vector<Emotion>& emotions);
std::string renderNearMiss(const std::vector<NearMiss>& pooled,
                           const std::vector<NearMiss>& individual,
                           const std::vector<Emotion>& emotions, int barWidth);

}  // namespace ta::app
