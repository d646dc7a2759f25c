#include "io/report_csv.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "io/atomic_file.hpp"
#include "io/report_conditions.hpp"
#include "io/report_explain.hpp"
#include "io/report_significance.hpp"

namespace ta::io {
namespace {

std::string cell(double v) {
  if (!std::isfinite(v)) return "";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.10g", v);
  return buffer;
}

// Quote names that could contain separators.
std::string text(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s)
    out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::vector<std::string> codes(const std::vector<Emotion>& emotions) {
  std::vector<std::string> out;
  for (const Emotion& e : emotions)
    out.push_back(e.code);
  return out;
}

std::string nearMissCsv(const std::vector<NearMiss>& nearMiss,
                        const std::vector<Emotion>& emotions) {
  std::string out =
      "loss,emotion,classifier_decrease_percent,class_frequency_decrease_percent,bar\n";
  for (const NearMiss& m : nearMiss)
    for (size_t i = 0; i < emotions.size(); ++i)
      out += text(m.key) + "," + emotions[i].code + "," + cell(m.classifierDecrease[i]) + "," +
             cell(m.classFrequencyDecrease[i]) + "," + cell(m.bar[i]) + "\n";
  return out;
}

}  // namespace

std::string csvNumber(double v) {
  return cell(v);
}
std::string csvText(const std::string& s) {
  return text(s);
}

std::string matrixCsv(const Eigen::MatrixXd& m, const std::vector<std::string>& rowNames,
                      const std::vector<std::string>& colNames, const std::string& corner) {
  std::string out = text(corner);
  for (const std::string& c : colNames)
    out += "," + text(c);
  out += "\n";
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    out += text(size_t(i) < rowNames.size() ? rowNames[size_t(i)] : std::to_string(i));
    for (Eigen::Index j = 0; j < m.cols(); ++j)
      out += "," + cell(m(i, j));
    out += "\n";
  }
  return out;
}

std::string lossTableCsv(const LossTable& pooled, const LossTable* individual,
                         const std::vector<Emotion>& emotions) {
  std::string out =
      "emotion,samples_flag,classifier_pooled,classifier_individual,class_frequency,"
      "chance,worst_case\n";
  for (size_t i = 0; i < emotions.size(); ++i)
    out += emotions[i].code + "," + (pooled.classifier.hasSamples[i] ? "1" : "0") + "," +
           cell(pooled.classifier.perClass[i]) + "," +
           (individual ? cell(individual->classifier.perClass[i]) : "") + "," +
           cell(pooled.classFrequency.perClass[i]) + "," + cell(pooled.chance.perClass[i]) + "," +
           cell(pooled.worstCase.perClass[i]) + "\n";
  out += "average," + std::to_string(pooled.classifier.classesWithSamples) + "," +
         cell(pooled.classifier.average) + "," +
         (individual ? cell(individual->classifier.average) : "") + "," +
         cell(pooled.classFrequency.average) + "," + cell(pooled.chance.average) + "," +
         cell(pooled.worstCase.average) + "\n";
  return out;
}

std::vector<std::pair<std::string, std::string>> reportCsvTables(const Analysis& a) {
  std::vector<std::pair<std::string, std::string>> tables;
  auto put = [&](const std::string& name, std::string body) {
    tables.emplace_back(name, std::move(body));
  };
  const std::vector<std::string> emotionCodes = codes(a.emotions);

  if (a.affectPooled) {
    const CvResult& p = *a.affectPooled;
    std::string acc = "emotion,samples,accuracy_pooled,accuracy_individual\n";
    for (size_t i = 0; i < a.emotions.size(); ++i) {
      const auto k = Eigen::Index(i);
      const double n = p.confusion.row(k).sum();
      acc += emotionCodes[i] + "," + cell(n) + "," + cell(n > 0 ? p.confusion(k, k) / n : NAN) +
             "," + (a.affectIndividual ? cell(a.affectIndividual->rowNormalised(k, k)) : "") + "\n";
    }
    acc += "overall," + cell(p.confusion.sum()) + "," + cell(p.accuracy) + "," +
           (a.affectIndividual ? cell(a.affectIndividual->accuracy) : "") + "\n";
    put("affect_accuracy.csv", acc);
    put("affect_confusion_pooled.csv", matrixCsv(p.confusion, emotionCodes, emotionCodes));
    if (a.affectIndividual) {
      put("affect_confusion_individual.csv",
          matrixCsv(a.affectIndividual->rowNormalised, emotionCodes, emotionCodes));
      std::string parts = "participant,accuracy\n";
      for (size_t q = 0; q < a.affectIndividual->participantAccuracy.size(); ++q)
        parts += std::to_string(q) + "," + cell(a.affectIndividual->participantAccuracy[q]) + "\n";
      put("affect_participant_accuracy.csv", parts);
    }
  }
  if (a.grid) {
    const AffectGridResults& g = *a.grid;
    for (size_t k = 0; k < g.pooled.size(); ++k)
      put("loss_" + g.pooled[k].key + ".csv",
          lossTableCsv(g.pooled[k], g.individual.empty() ? nullptr : &g.individual[k], a.emotions));
    put("near_miss_pooled.csv", nearMissCsv(g.nearMissPooled, a.emotions));
    if (!g.individual.empty())
      put("near_miss_individual.csv", nearMissCsv(g.nearMissIndividual, a.emotions));
    std::string dec = "rule,loss,accuracy";
    for (const LossTable& t : g.decisions.front().tables)
      dec += ",average_" + text(t.key);
    dec += "\n";
    for (const DecisionEvaluation& d : g.decisions) {
      dec += std::string(d.rule == DecisionRule::Argmax ? "argmax" : "minimum_expected_loss") +
             "," + text(d.lossKey) + "," + cell(d.accuracy);
      for (const LossTable& t : d.tables)
        dec += "," + cell(t.classifier.average);
      dec += "\n";
    }
    put("decisions.csv", dec);
  }
  if (a.gesturePooled) {
    put("gesture_confusion.csv",
        matrixCsv(a.gesturePooled->confusion, a.gesturePooled->classes, a.gesturePooled->classes));
    std::string top = "truth,decided,count,fraction_of_truth\n";
    for (const GestureConfusion& c : a.topGestureConfusions)
      top += text(a.gesturePooled->classes[size_t(c.truth)]) + "," +
             text(a.gesturePooled->classes[size_t(c.decided)]) + "," + cell(c.count) + "," +
             cell(c.fractionOfTruth) + "\n";
    put("gesture_top_confusions.csv", top);
  }
  if (a.sweep) {
    std::string sw = "alpha,accuracy_rf_gestures,accuracy_oracle_gestures\n";
    for (size_t i = 0; i < a.sweep->alphas.size(); ++i)
      sw += cell(a.sweep->alphas[i]) + "," + cell(a.sweep->recogniserAccuracy[i]) + "," +
            cell(a.sweep->oracleAccuracy[i]) + "\n";
    put("fusion_sweep.csv", sw);
    put("fusion_priors.csv",
        matrixCsv(a.priors->emotionGivenGesture, a.gestureLabels, emotionCodes, "gesture"));
  }
  for (auto& table : significanceCsvTables(a.significance))
    tables.push_back(std::move(table));
  for (auto& table : explanationCsvTables(a))
    tables.push_back(std::move(table));
  for (auto& table : conditionsCsvTables(a))
    tables.push_back(std::move(table));
  return tables;
}

std::vector<std::string> writeReportCsv(
    const Analysis& a, const std::string& dir,
    const std::vector<std::pair<std::string, std::string>>& extra) {
  std::error_code ec;
  const bool created = !std::filesystem::exists(dir, ec);
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error(dir + ": cannot create the directory: " + ec.message());
  std::vector<std::pair<std::string, std::string>> files = reportCsvTables(a);
  files.insert(files.end(), extra.begin(), extra.end());
  std::vector<std::string> written;
  for (auto& [name, body] : files) {
    name = (std::filesystem::path(dir) / name).string();
    written.push_back(name);
  }
  try {
    writeFilesAtomically(files);  // all tables or none
  } catch (...) {
    if (created) std::filesystem::remove(dir, ec);  // only when left empty
    throw;
  }
  return written;
}

}  // namespace ta::io
