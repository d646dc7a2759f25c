#include "io/report_explain.hpp"

#include <cmath>
#include <cstdio>

#include "io/report_csv.hpp"
#include "io/report_json.hpp"

namespace ta::io {
namespace {

using json = nlohmann::ordered_json;

json reason(const std::string& r) {
  return r.empty() ? json(nullptr) : json(r);
}

json pairsJson(const RecogniserMetrics& r, const std::vector<int>& sampleTrial) {
  json out = json::array();
  for (const ConfusedPair& p : r.confusedPairs) {
    json trials = json::array();
    for (int s : p.samples)
      trials.push_back(size_t(s) < sampleTrial.size() ? sampleTrial[size_t(s)] : s);
    out.push_back({{"a", r.classes[size_t(p.a)]},
                   {"b", r.classes[size_t(p.b)]},
                   {"a_as_b", p.aAsB},
                   {"b_as_a", p.bAsA},
                   {"count", p.count},
                   {"share_of_errors", number(p.shareOfErrors)},
                   {"trials", std::move(trials)}});
  }
  return out;
}

// The class's 95% intervals (docs/report.md#intervals-and-tests), appended to its entry.
void addClassIntervals(json& entry, const ClassIntervals* ci, size_t c) {
  if (!ci || c >= ci->precision.size()) return;
  for (auto [name, interval] : {std::pair{"precision", &ci->precision[c]},
                                {"recall", &ci->recall[c]},
                                {"f1", &ci->f1[c]}}) {
    entry[std::string(name) + "_lower"] = number(interval->lower);
    entry[std::string(name) + "_upper"] = number(interval->upper);
  }
}

json recogniserJson(const RecogniserMetrics& r, const std::vector<int>& sampleTrial,
                    const ClassIntervals* intervals) {
  const ClassMetrics& m = r.metrics;
  json classes = json::array();
  for (size_t c = 0; c < r.classes.size(); ++c) {
    json entry = {{"class", r.classes[c]},
                  {"samples", m.support[c]},
                  {"precision", number(m.precision[c])},
                  {"recall", number(m.recall[c])},
                  {"f1", number(m.f1[c])}};
    addClassIntervals(entry, intervals, c);
    classes.push_back(std::move(entry));
  }
  return {{"title", r.title},
          {"samples", m.samples},
          {"accuracy", number(m.accuracy)},
          {"macro_f1", number(m.macroF1)},
          {"balanced_accuracy", number(m.balancedAccuracy)},
          {"kappa", number(m.kappa)},
          {"classes", std::move(classes)},
          {"confused_pairs", pairsJson(r, sampleTrial)}};
}

json groupsJson(const std::vector<GroupImportance>& groups) {
  json out = json::array();
  for (const GroupImportance& g : groups)
    out.push_back({{"name", g.name},
                   {"features", g.features},
                   {"permutation", number(g.permutation)},
                   {"impurity", number(g.impurity)}});
  return out;
}

json importanceJson(const FeatureImportance& imp, const std::vector<FeatureInfo>& features) {
  json list = json::array();
  for (size_t k = 0; k < imp.ranking.size(); ++k) {
    const size_t f = size_t(imp.ranking[k]);
    list.push_back({{"rank", k + 1},
                    {"feature", features[f].name},
                    {"column", features[f].column},
                    {"permutation", number(imp.permutation[f])},
                    {"permutation_sd", number(imp.permutationSpread[f])},
                    {"impurity", number(imp.impurity[f])},
                    {"impurity_sd", number(imp.impuritySpread[f])}});
  }
  return {{"method", "out-of-bag permutation (accuracy drop) and impurity (mean decrease in Gini)"},
          {"forests", imp.forests},
          {"trees", imp.trees},
          {"features", std::move(list)},
          {"by_group", groupsJson(groupImportance(features, imp, FeatureGrouping::Group))},
          {"by_sensor", groupsJson(groupImportance(features, imp, FeatureGrouping::Sensor))},
          {"by_statistic", groupsJson(groupImportance(features, imp, FeatureGrouping::Statistic))}};
}

json participantImportanceJson(const Explanation& e) {
  json rows = json::array();
  for (size_t p = 0; p < e.participantImportance.permutation.size(); ++p) {
    const auto& v = e.participantImportance.permutation[p];
    if (v.empty()) continue;
    json values = json::array();
    for (double x : v)
      values.push_back(number(x));
    rows.push_back({{"participant", p < e.participants.size() ? e.participants[p].id : ""},
                    {"permutation", std::move(values)}});
  }
  return {{"trees", e.participantImportance.trees}, {"participants", std::move(rows)}};
}

json featuresJson(const std::vector<FeatureInfo>& features) {
  json out = json::array();
  for (const FeatureInfo& f : features)
    out.push_back({{"column", f.column},
                   {"name", f.name},
                   {"sensor", f.sensor},
                   {"group", f.group},
                   {"statistic", f.statistic}});
  return out;
}

json perParticipantJson(const Analysis& a) {
  const Explanation& e = a.explanation;
  json rows = json::array();
  for (const ParticipantResult& p : e.participants)
    rows.push_back({{"participant", p.id},
                    {"samples", p.samples},
                    {"pooled", number(p.pooled)},
                    {"individual", number(p.individual)},
                    {"lopo", number(p.lopo)}});
  return {{"pooled_accuracy", number(e.pooledAccuracy)},
          {"individual_mean", a.affectIndividual ? number(a.affectIndividual->accuracy) : json()},
          {"lopo_mean", a.affectLopo ? number(a.affectLopo->accuracy) : json()},
          {"lopo_absent_reason", reason(a.affectLopoAbsentReason)},
          {"participants", std::move(rows)}};
}

// The class's interval cells: empty when the report has no intervals.
std::string classIntervalCells(const ClassIntervals* ci, size_t c) {
  if (!ci || c >= ci->precision.size()) return ",,,,,";
  return csvNumber(ci->precision[c].lower) + "," + csvNumber(ci->precision[c].upper) + "," +
         csvNumber(ci->recall[c].lower) + "," + csvNumber(ci->recall[c].upper) + "," +
         csvNumber(ci->f1[c].lower) + "," + csvNumber(ci->f1[c].upper);
}

std::string perClassCsv(const Explanation& e, const Significance& s) {
  std::string out =
      "recogniser,class,samples,precision,recall,f1,precision_lower,precision_upper,recall_lower,"
      "recall_upper,f1_lower,f1_upper\n";
  for (const RecogniserMetrics& r : e.recognisers) {
    const ClassMetrics& m = r.metrics;
    const ClassIntervals* ci = s.classIntervals(r.key);
    for (size_t c = 0; c < r.classes.size(); ++c)
      out += r.key + "," + csvText(r.classes[c]) + "," + csvNumber(m.support[c]) + "," +
             csvNumber(m.precision[c]) + "," + csvNumber(m.recall[c]) + "," + csvNumber(m.f1[c]) +
             "," + classIntervalCells(ci, c) + "\n";
  }
  return out;
}

std::string summaryCsv(const Explanation& e) {
  std::string out = "recogniser,samples,accuracy,macro_f1,balanced_accuracy,kappa\n";
  for (const RecogniserMetrics& r : e.recognisers)
    out += r.key + "," + csvNumber(r.metrics.samples) + "," + csvNumber(r.metrics.accuracy) + "," +
           csvNumber(r.metrics.macroF1) + "," + csvNumber(r.metrics.balancedAccuracy) + "," +
           csvNumber(r.metrics.kappa) + "\n";
  return out;
}

std::string pairsCsv(const Explanation& e) {
  std::string out = "recogniser,a,b,a_as_b,b_as_a,count,share_of_errors\n";
  for (const RecogniserMetrics& r : e.recognisers)
    for (const ConfusedPair& p : r.confusedPairs)
      out += r.key + "," + csvText(r.classes[size_t(p.a)]) + "," + csvText(r.classes[size_t(p.b)]) +
             "," + csvNumber(p.aAsB) + "," + csvNumber(p.bAsA) + "," + csvNumber(p.count) + "," +
             csvNumber(p.shareOfErrors) + "\n";
  return out;
}

std::string participantsCsv(const Explanation& e) {
  std::string out = "participant,samples,pooled,individual,lopo\n";
  for (const ParticipantResult& p : e.participants)
    out += csvText(p.id) + "," + std::to_string(p.samples) + "," + csvNumber(p.pooled) + "," +
           csvNumber(p.individual) + "," + csvNumber(p.lopo) + "\n";
  return out;
}

std::string groupsCsv(const Explanation& e) {
  std::string out = "recogniser,grouping,name,features,permutation,impurity\n";
  auto add = [&](const char* key, const std::optional<FeatureImportance>& imp) {
    if (!imp) return;
    for (auto [by, name] :
         {std::pair{FeatureGrouping::Group, "group"}, std::pair{FeatureGrouping::Sensor, "sensor"},
          std::pair{FeatureGrouping::Statistic, "statistic"}})
      for (const GroupImportance& g : groupImportance(e.features, *imp, by))
        out += std::string(key) + "," + name + "," + csvText(g.name) + "," +
               std::to_string(g.features) + "," + csvNumber(g.permutation) + "," +
               csvNumber(g.impurity) + "\n";
  };
  add("affect", e.affectImportance);
  add("gesture", e.gestureImportance);
  return out;
}

std::string participantImportanceCsv(const Explanation& e) {
  std::string out = "participant";
  for (const FeatureInfo& f : e.features)
    out += "," + csvText(f.name);
  out += "\n";
  for (size_t p = 0; p < e.participantImportance.permutation.size(); ++p) {
    const auto& v = e.participantImportance.permutation[p];
    if (v.empty()) continue;
    out += csvText(p < e.participants.size() ? e.participants[p].id : std::to_string(p));
    for (double x : v)
      out += "," + csvNumber(x);
    out += "\n";
  }
  return out;
}

}  // namespace

std::string importanceCsv(const FeatureImportance& imp, const std::vector<FeatureInfo>& features) {
  std::string out =
      "rank,feature,column,sensor,group,statistic,permutation,permutation_sd,impurity,"
      "impurity_sd\n";
  for (size_t k = 0; k < imp.ranking.size(); ++k) {
    const size_t f = size_t(imp.ranking[k]);
    const FeatureInfo& i = features[f];
    out += std::to_string(k + 1) + "," + csvText(i.name) + "," + csvText(i.column) + "," +
           csvText(i.sensor) + "," + csvText(i.group) + "," + csvText(i.statistic) + "," +
           csvNumber(imp.permutation[f]) + "," + csvNumber(imp.permutationSpread[f]) + "," +
           csvNumber(imp.impurity[f]) + "," + csvNumber(imp.impuritySpread[f]) + "\n";
  }
  return out;
}

json explanationJson(const Analysis& a) {
  const Explanation& e = a.explanation;
  json perClass = json::object();
  for (const RecogniserMetrics& r : e.recognisers)
    perClass[r.key] = recogniserJson(r, a.sampleTrial, a.significance.classIntervals(r.key));
  json importance = {
      {"absent_reason", reason(e.importanceAbsentReason)},
      {"features", featuresJson(e.features)},
      {"affect",
       e.affectImportance ? importanceJson(*e.affectImportance, e.features) : json(nullptr)},
      {"gesture",
       e.gestureImportance ? importanceJson(*e.gestureImportance, e.features) : json(nullptr)},
      {"per_participant", e.affectImportance ? participantImportanceJson(e) : json(nullptr)}};
  return {{"per_class", std::move(perClass)},
          {"per_participant", perParticipantJson(a)},
          {"importance", std::move(importance)}};
}

std::vector<std::pair<std::string, std::string>> explanationCsvTables(const Analysis& a) {
  const Explanation& e = a.explanation;
  std::vector<std::pair<std::string, std::string>> tables;
  if (!e.recognisers.empty()) {
    tables.emplace_back("recognisers.csv", summaryCsv(e));
    tables.emplace_back("per_class.csv", perClassCsv(e, a.significance));
    tables.emplace_back("confused_pairs.csv", pairsCsv(e));
  }
  if (!e.participants.empty()) tables.emplace_back("per_participant.csv", participantsCsv(e));
  if (e.affectImportance)
    tables.emplace_back("importance_affect.csv", importanceCsv(*e.affectImportance, e.features));
  if (e.gestureImportance)
    tables.emplace_back("importance_gesture.csv", importanceCsv(*e.gestureImportance, e.features));
  if (e.affectImportance || e.gestureImportance)
    tables.emplace_back("importance_groups.csv", groupsCsv(e));
  if (e.affectImportance)
    tables.emplace_back("importance_per_participant.csv", participantImportanceCsv(e));
  return tables;
}

}  // namespace ta::io
