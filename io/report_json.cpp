#include "io/report_json.hpp"

#include <cmath>

#include "core/isa.hpp"
#include "io/report_conditions.hpp"
#include "io/report_explain.hpp"
#include "io/report_significance.hpp"

namespace ta::io {

using json = nlohmann::ordered_json;

json number(double v) {
  return std::isfinite(v) ? json(v) : json(nullptr);
}

json matrixJson(const Eigen::MatrixXd& m) {
  json rows = json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    json row = json::array();
    for (Eigen::Index j = 0; j < m.cols(); ++j)
      row.push_back(number(m(i, j)));
    rows.push_back(std::move(row));
  }
  return rows;
}

namespace {

json emotionsJson(const std::vector<Emotion>& emotions) {
  json out = json::array();
  for (const Emotion& e : emotions)
    out.push_back(
        {{"code", e.code}, {"name", e.name}, {"valence", e.valence}, {"arousal", e.arousal}});
  return out;
}

json gridJson(const ConfusionGrid& g) {
  Eigen::MatrixXd cells = g.cells;
  return {{"title", g.title}, {"cells", matrixJson(cells)}};
}

json cvJson(const CvResult& r, bool individual) {
  json j = {{"accuracy", number(r.accuracy)},
            {"pooled_accuracy", number(r.pooledAccuracy)},
            {"classes", r.classes},
            {"confusion", matrixJson(r.confusion)},
            {"row_normalised", matrixJson(r.rowNormalised)},
            {"seconds", r.seconds}};
  json perClass = json::array();
  for (size_t c = 0; c < r.classes.size(); ++c) {
    const double n =
        r.confusion.rows() > Eigen::Index(c) ? r.confusion.row(Eigen::Index(c)).sum() : 0;
    const double rn = r.rowNormalised.rows() > Eigen::Index(c)
                          ? r.rowNormalised(Eigen::Index(c), Eigen::Index(c))
                          : std::nan("");
    perClass.push_back(
        {{"class", r.classes[c]},
         {"samples", n},
         {"accuracy", number(individual ? rn
                                        : (n > 0 ? r.confusion(Eigen::Index(c), Eigen::Index(c)) / n
                                                 : std::nan("")))},
         {"precision", number(c < r.precision.size() ? r.precision[c] : std::nan(""))},
         {"recall", number(c < r.recall.size() ? r.recall[c] : std::nan(""))},
         {"f1", number(c < r.f1.size() ? r.f1[c] : std::nan(""))}});
  }
  j["per_class"] = std::move(perClass);
  if (individual) {
    json acc = json::array();
    for (double v : r.participantAccuracy)
      acc.push_back(number(v));
    j["participant_accuracy"] = std::move(acc);
  }
  return j;
}

json decisionJson(const DecisionEvaluation& d) {
  json averages = json::object();
  for (const LossTable& t : d.tables)
    averages[t.key] = number(t.classifier.average);
  return {{"rule", d.rule == DecisionRule::Argmax ? "argmax" : "minimum_expected_loss"},
          {"loss", d.lossKey.empty() ? json(nullptr) : json(d.lossKey)},
          {"accuracy", number(d.accuracy)},
          {"average_expected_loss", std::move(averages)}};
}

}  // namespace

json lossTablesJson(const std::vector<LossTable>& tables, const std::vector<Emotion>& emotions,
                    const Eigen::VectorXd& samples) {
  json out = json::object();
  for (const LossTable& t : tables) {
    json rows = json::array();
    for (size_t i = 0; i < emotions.size(); ++i) {
      rows.push_back({{"emotion", emotions[i].code},
                      {"name", emotions[i].name},
                      {"samples", i < size_t(samples.size()) ? samples(Eigen::Index(i)) : 0.0},
                      {"has_samples", bool(t.classifier.hasSamples[i])},
                      {"classifier", number(t.classifier.perClass[i])},
                      {"class_frequency", number(t.classFrequency.perClass[i])},
                      {"chance", number(t.chance.perClass[i])},
                      {"worst_case", number(t.worstCase.perClass[i])}});
    }
    out[t.key] = {{"name", t.name},
                  {"per_emotion", std::move(rows)},
                  {"average",
                   {{"classifier", number(t.classifier.average)},
                    {"class_frequency", number(t.classFrequency.average)},
                    {"chance", number(t.chance.average)},
                    {"worst_case", number(t.worstCase.average)},
                    {"emotions_with_samples", t.classifier.classesWithSamples}}}};
  }
  return out;
}

json nearMissJson(const std::vector<NearMiss>& nearMiss, const std::vector<Emotion>& emotions) {
  json out = json::object();
  for (const NearMiss& m : nearMiss) {
    json rows = json::array();
    for (size_t i = 0; i < emotions.size(); ++i)
      rows.push_back({{"emotion", emotions[i].code},
                      {"classifier_decrease_percent", number(m.classifierDecrease[i])},
                      {"class_frequency_decrease_percent", number(m.classFrequencyDecrease[i])},
                      {"bar", number(m.bar[i])}});
    out[m.key] = std::move(rows);
  }
  return out;
}

json confusionEvaluationJson(const ConfusionEvaluation& ev, const std::vector<Loss>& losses,
                             const std::string& source) {
  json lossMatrices = json::object();
  for (const Loss& l : losses)
    lossMatrices[l.key] = {
        {"name", l.name}, {"symmetric", l.symmetric()}, {"matrix", matrixJson(l.matrix)}};
  json classAcc = json::array();
  for (double v : ev.classAccuracy)
    classAcc.push_back(number(v));
  return {{"schema", "touchaffect.evaluate"},
          {"schema_version", kReportSchemaVersion},
          {"source", source},
          {"emotions", emotionsJson(ev.emotions)},
          {"confusion", matrixJson(ev.confusion)},
          {"samples", ev.samples.sum()},
          {"accuracy", number(ev.accuracy)},
          {"emotion_accuracy", std::move(classAcc)},
          {"loss_matrices", std::move(lossMatrices)},
          {"losses", lossTablesJson(ev.tables, ev.emotions, ev.samples)},
          {"near_miss", nearMissJson(ev.nearMiss, ev.emotions)}};
}

json analysisJson(const Analysis& a) {
  const AnalysisOptions& o = a.options;
  json j = {
      {"schema", "touchaffect.report"},
      {"schema_version", kReportSchemaVersion},
      {"isa", isaName(isaLevel())},
      {"study",
       {{"name", a.studyName},
        {"participants", a.summary.participants},
        {"trials", a.summary.trials},
        {"samples_analysed", a.sampleTrial.size()},
        {"subset", a.subsetName}}},
      {"options",
       {{"trees", o.forest.trees},
        {"mtry", o.forest.mtry},
        {"folds", o.folds},
        {"seed", o.seed},
        {"forest_seed", o.forest.seed},
        {"prior_scaling", o.priorScaling == PriorScaling::ShiftToZero ? "rating_minus_1" : "raw"},
        {"alpha_step", o.alphaStep}}},
      {"emotions", emotionsJson(a.emotions)},
      {"gestures", a.gestureLabels},
      {"features", a.featureNames}};
  if (!o.learner.isForest()) j["options"]["learner"] = learnerName(o.learner.kind);
  auto reason = [](const std::string& r) { return r.empty() ? json(nullptr) : json(r); };
  j["affect"] = {
      {"pooled", a.affectPooled ? cvJson(*a.affectPooled, false) : json(nullptr)},
      {"individual", a.affectIndividual ? cvJson(*a.affectIndividual, true) : json(nullptr)},
      {"individual_absent_reason", reason(a.affectIndividualAbsentReason)},
      {"absent_reason", reason(a.affectAbsentReason)}};
  json gesture = {{"pooled", a.gesturePooled ? cvJson(*a.gesturePooled, false) : json(nullptr)},
                  {"absent_reason", reason(a.gestureAbsentReason)}};
  json top = json::array();
  for (const GestureConfusion& c : a.topGestureConfusions)
    top.push_back({{"truth", a.gestureLabels[size_t(c.truth)]},
                   {"decided", a.gestureLabels[size_t(c.decided)]},
                   {"count", c.count},
                   {"fraction_of_truth", c.fractionOfTruth}});
  gesture["top_confusions"] = std::move(top);
  j["gesture"] = std::move(gesture);

  if (a.grid) {
    const AffectGridResults& g = *a.grid;
    const Eigen::VectorXd samples = a.affectPooled->confusion.rowwise().sum();
    json decisions = json::array();
    for (const DecisionEvaluation& d : g.decisions)
      decisions.push_back(decisionJson(d));
    j["grid"] = {
        {"losses",
         {{"pooled", lossTablesJson(g.pooled, a.emotions, samples)},
          {"individual", g.individual.empty()
                             ? json(nullptr)
                             : lossTablesJson(g.individual, a.emotions, samples)}}},
        {"near_miss",
         {{"pooled", nearMissJson(g.nearMissPooled, a.emotions)},
          {"individual",
           g.individual.empty() ? json(nullptr) : nearMissJson(g.nearMissIndividual, a.emotions)}}},
        {"confusion_grid",
         {{"pooled", gridJson(g.gridPooled)},
          {"individual", g.individual.empty() ? json(nullptr) : gridJson(g.gridIndividual)},
          {"perfect", gridJson(g.gridPerfect)}}},
        {"decisions", std::move(decisions)},
        {"chosen_decision", decisionJson(g.chosen)}};
  } else {
    j["grid"] = nullptr;
  }
  j["grid_absent_reason"] = reason(a.gridAbsentReason);

  if (a.sweep) {
    const FusionSweep& s = *a.sweep;
    json curve = json::array();
    for (size_t i = 0; i < s.alphas.size(); ++i)
      curve.push_back({{"alpha", s.alphas[i]},
                       {"accuracy_rf_gestures", s.recogniserAccuracy[i]},
                       {"accuracy_oracle_gestures", s.oracleAccuracy[i]}});
    json uniform = json::array();
    for (size_t g = 0; g < a.priors->uniform.size(); ++g)
      if (a.priors->uniform[g]) uniform.push_back(a.gestureLabels[g]);
    j["fusion"] = {{"direct_accuracy", s.directAccuracy},
                   {"best_alpha_rf_gestures", s.bestAlphaRecogniser},
                   {"best_accuracy_rf_gestures", s.bestAccuracyRecogniser},
                   {"best_alpha_oracle_gestures", s.bestAlphaOracle},
                   {"best_accuracy_oracle_gestures", s.bestAccuracyOracle},
                   {"sweep", std::move(curve)},
                   {"prior_emotion_given_gesture", matrixJson(a.priors->emotionGivenGesture)},
                   {"uniform_prior_gestures", std::move(uniform)}};
  } else {
    j["fusion"] = nullptr;
  }
  j["fusion_absent_reason"] = reason(a.fusionAbsentReason);
  j["significance"] = significanceJson(a.significance);
  j["timings_seconds"] = {{"features", a.timings.features},
                          {"affect_pooled", a.timings.affectPooled},
                          {"affect_individual", a.timings.affectIndividual},
                          {"gesture_pooled", a.timings.gesturePooled},
                          {"evaluation", a.timings.evaluation},
                          {"significance", a.timings.significance},
                          {"total", a.timings.total},
                          {"affect_lopo", a.timings.affectLopo},
                          {"importance", a.timings.importance}};
  json explanation = explanationJson(a);  // kept alive while its items are moved out
  for (auto& [key, value] : explanation.items())
    j[key] = std::move(value);
  if (!a.byCondition.empty()) j["by_condition"] = conditionsJson(a);
  return j;
}

std::string toText(const json& j) {
  return j.dump(2) + "\n";
}

}  // namespace ta::io
