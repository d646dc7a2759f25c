#pragma once
// JSON for `touchaffect report --json` and `touchaffect evaluate --json`. The schema is
// documented in docs/report.md and kept stable: add fields, never rename or remove them.
// Numbers that are undefined (a row without samples, a near miss without errors) are null.
#include <nlohmann/json.hpp>
#include <string>

#include "core/evaluation/analysis.hpp"
#include "core/evaluation/losses.hpp"

namespace ta::io {

inline constexpr int kReportSchemaVersion = 1;

// The building blocks of every JSON result: a number, null when it is not finite (NaN or
// infinite), and a matrix as an array of rows of such numbers.
nlohmann::ordered_json number(double v);
nlohmann::ordered_json matrixJson(const Eigen::MatrixXd& m);

// {"LD": {...}, "LE": {...}, ...}: per-emotion expected loss of the classifier and of each
// baseline (class_frequency, chance, worst_case) and their averages. `samples` per emotion.
nlohmann::ordered_json lossTablesJson(const std::vector<LossTable>& tables,
                                      const std::vector<Emotion>& emotions,
                                      const Eigen::VectorXd& samples);
nlohmann::ordered_json nearMissJson(const std::vector<NearMiss>& nearMiss,
                                    const std::vector<Emotion>& emotions);

nlohmann::ordered_json confusionEvaluationJson(const ConfusionEvaluation& evaluation,
                                               const std::vector<Loss>& losses,
                                               const std::string& source);
nlohmann::ordered_json analysisJson(const Analysis& analysis);

// Pretty-printed with a trailing newline.
std::string toText(const nlohmann::ordered_json& j);

}  // namespace ta::io
