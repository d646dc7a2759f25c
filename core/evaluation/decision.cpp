#include "core/evaluation/decision.hpp"

#include <algorithm>
#include <cctype>
#include <sstream>
#include <stdexcept>

#include "core/error.hpp"

namespace ta {

std::vector<int> decide(const Eigen::MatrixXf& probabilities, DecisionRule rule,
                        const Eigen::MatrixXd& loss) {
  const Eigen::Index n = probabilities.rows(), c = probabilities.cols();
  if (rule == DecisionRule::MinimumExpectedLoss && (loss.rows() != c || loss.cols() != c))
    throw std::invalid_argument("minimum-expected-loss decision needs a " + std::to_string(c) +
                                "x" + std::to_string(c) + " loss matrix");
  std::vector<int> out(size_t(n), -1);
  Eigen::RowVectorXd risk(c);
  for (Eigen::Index k = 0; k < n; ++k) {
    const Eigen::RowVectorXd p = probabilities.row(k).cast<double>();
    if (!(p.sum() > 0)) continue;  // untested sample
    Eigen::Index best = 0;
    if (rule == DecisionRule::Argmax) {
      for (Eigen::Index j = 1; j < c; ++j)
        if (p(j) > p(best)) best = j;
    } else {
      // risk(j) = sum_i L(e_j; e_i) P(e_i | x) with loss(i, j) = L(e_j; e_i).
      risk = p * loss;
      for (Eigen::Index j = 1; j < c; ++j)
        if (risk(j) < risk(best) - 1e-12) best = j;
    }
    out[size_t(k)] = int(best);
  }
  return out;
}

Eigen::MatrixXd confusionFromDecisions(const std::vector<int>& truth,
                                       const std::vector<int>& decided, int classCount) {
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(classCount, classCount);
  for (size_t k = 0; k < truth.size() && k < decided.size(); ++k)
    if (truth[k] >= 0 && truth[k] < classCount && decided[k] >= 0 && decided[k] < classCount)
      m(truth[k], decided[k]) += 1;
  return m;
}

double accuracyOf(const std::vector<int>& truth, const std::vector<int>& decided) {
  int64_t tested = 0, right = 0;
  for (size_t k = 0; k < truth.size() && k < decided.size(); ++k) {
    if (decided[k] < 0 || truth[k] < 0) continue;
    ++tested;
    right += decided[k] == truth[k];
  }
  return tested > 0 ? double(right) / double(tested) : 0.0;
}

DecisionEvaluation evaluateDecision(const Eigen::MatrixXf& probabilities,
                                    const std::vector<int>& truth, const DecisionOptions& options,
                                    const std::vector<Loss>& losses) {
  DecisionEvaluation ev;
  ev.rule = options.rule;
  Eigen::MatrixXd lossMatrix;
  if (options.rule == DecisionRule::MinimumExpectedLoss) {
    ev.lossKey = options.lossKey;
    auto it = std::find_if(losses.begin(), losses.end(),
                           [&](const Loss& l) { return l.key == options.lossKey; });
    if (it == losses.end())
      throw InputError("--decision-loss", "unknown loss '" + options.lossKey + "'");
    lossMatrix = it->matrix;
  }
  const int c = int(probabilities.cols());
  ev.decided = decide(probabilities, options.rule, lossMatrix);
  ev.confusion = confusionFromDecisions(truth, ev.decided, c);
  ev.accuracy = accuracyOf(truth, ev.decided);
  const RowDistribution distribution = rowNormalise(ev.confusion);
  const Eigen::VectorXd counts = ev.confusion.rowwise().sum();
  ev.tables = lossTables(losses, distribution, counts);
  return ev;
}

EmotionSubset allEmotions() {
  return {"all emotions", {}};
}

namespace {
EmotionSubset where(const std::vector<Emotion>& emotions, std::string name, auto predicate) {
  EmotionSubset s;
  s.name = std::move(name);
  for (size_t i = 0; i < emotions.size(); ++i)
    if (predicate(emotions[i])) s.emotions.push_back(int(i));
  return s;
}

std::string lower(std::string s) {
  for (char& ch : s)
    ch = char(std::tolower(static_cast<unsigned char>(ch)));
  return s;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return {};
  return s.substr(b, s.find_last_not_of(" \t") - b + 1);
}
}  // namespace

EmotionSubset positiveValence(const std::vector<Emotion>& emotions) {
  return where(emotions, "positive valence", [](const Emotion& e) { return e.valence > 0; });
}
EmotionSubset negativeValence(const std::vector<Emotion>& emotions) {
  return where(emotions, "negative valence", [](const Emotion& e) { return e.valence < 0; });
}
EmotionSubset highArousal(const std::vector<Emotion>& emotions) {
  return where(emotions, "high arousal", [](const Emotion& e) { return e.arousal > 0; });
}
EmotionSubset lowArousal(const std::vector<Emotion>& emotions) {
  return where(emotions, "low arousal", [](const Emotion& e) { return e.arousal < 0; });
}

EmotionSubset parseEmotionSubset(const std::string& spec, const std::vector<Emotion>& emotions) {
  const std::string s = lower(trim(spec));
  if (s.empty() || s == "all") return allEmotions();
  if (s == "positive-valence") return positiveValence(emotions);
  if (s == "negative-valence") return negativeValence(emotions);
  if (s == "high-arousal") return highArousal(emotions);
  if (s == "low-arousal") return lowArousal(emotions);
  EmotionSubset out;
  std::stringstream in(spec);
  std::string item;
  while (std::getline(in, item, ',')) {
    const std::string name = lower(trim(item));
    int found = -1;
    for (size_t i = 0; i < emotions.size(); ++i)
      if (lower(emotions[i].code) == name || lower(emotions[i].name) == name) found = int(i);
    if (found < 0)
      throw InputError("--subset",
                       "unknown emotion '" + trim(item) +
                           "': expected all, positive-valence, negative-valence, "
                           "high-arousal, low-arousal or a comma list of emotion codes");
    if (std::find(out.emotions.begin(), out.emotions.end(), found) == out.emotions.end())
      out.emotions.push_back(found);
  }
  std::sort(out.emotions.begin(), out.emotions.end());
  if (out.emotions.size() < 2)
    throw InputError("--subset", "a subset needs at least 2 emotions, got '" + spec + "'");
  for (int e : out.emotions)
    out.name += (out.name.empty() ? "" : ",") + emotions[size_t(e)].code;
  return out;
}

SubsetSelection selectEmotionSubset(const Study& study, const EmotionSubset& subset) {
  SubsetSelection sel;
  std::vector<int> classOf(study.emotions.size(), -1);
  if (subset.all()) {
    for (size_t e = 0; e < study.emotions.size(); ++e)
      sel.classEmotion.push_back(int(e));
  } else {
    sel.classEmotion = subset.emotions;
  }
  for (size_t k = 0; k < sel.classEmotion.size(); ++k) {
    const int e = sel.classEmotion[k];
    if (e < 0 || size_t(e) >= study.emotions.size())
      throw std::invalid_argument("emotion subset index out of range");
    classOf[size_t(e)] = int(k);
    sel.emotions.push_back(study.emotions[size_t(e)]);
    const Emotion& em = study.emotions[size_t(e)];
    sel.classes.push_back(em.code.empty() ? em.name : em.code);
  }
  for (size_t t = 0; t < study.trials.size(); ++t) {
    const Trial& trial = study.trials[t];
    if (trial.emotion < 0 || classOf[size_t(trial.emotion)] < 0) continue;
    sel.trials.push_back(int(t));
    sel.labels.push_back(classOf[size_t(trial.emotion)]);
    sel.gestureLabels.push_back(trial.gesture);
    sel.participants.push_back(trial.participant);
  }
  return sel;
}

FeatureMatrix selectRows(const FeatureMatrix& x, const std::vector<int>& rows) {
  FeatureMatrix out(Eigen::Index(rows.size()), x.cols());
  for (size_t k = 0; k < rows.size(); ++k)
    out.row(Eigen::Index(k)) = x.row(rows[k]);
  return out;
}

}  // namespace ta
