#include "core/evaluation/losses.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "core/evaluation/statistics.hpp"

namespace ta {
namespace {

// Position on Russell's circumplex: the centre emotion at the origin, the others on a circle of
// diameter 1 at their compass direction on the grid.
Eigen::Vector2d circumplexPoint(const Emotion& e) {
  if (e.valence == 0 && e.arousal == 0) return Eigen::Vector2d::Zero();
  const double angle = std::atan2(double(e.arousal), double(e.valence));
  return 0.5 * Eigen::Vector2d(std::cos(angle), std::sin(angle));
}

double lossValue(const std::string& key, const Emotion& truth, const Emotion& decided) {
  const double dx = truth.valence - decided.valence;
  const double dy = truth.arousal - decided.arousal;
  if (key == "LD") return (dx == 0 && dy == 0) ? 0.0 : 1.0;
  if (key == "LE") return std::sqrt(dx * dx + dy * dy) / (2.0 * std::numbers::sqrt2);
  if (key == "LE2") return (dx * dx + dy * dy) / 8.0;
  if (key == "LC") return (circumplexPoint(truth) - circumplexPoint(decided)).norm();
  if (key == "LV") return std::abs(dx) / 2.0;
  if (key == "LA") return std::abs(dy) / 2.0;
  throw std::invalid_argument("unknown loss key '" + key + "'");
}

const char* lossName(const std::string& key) {
  if (key == "LD") return "discrete";
  if (key == "LE") return "Euclidean";
  if (key == "LE2") return "squared Euclidean";
  if (key == "LC") return "circumplex";
  if (key == "LV") return "valence";
  return "arousal";
}

ExpectedLosses finish(std::vector<double> values, const std::vector<bool>& hasSamples) {
  ExpectedLosses out;
  out.perClass = std::move(values);
  out.hasSamples = hasSamples;
  double sum = 0;
  for (size_t i = 0; i < out.perClass.size(); ++i) {
    if (!hasSamples[i]) continue;
    sum += out.perClass[i];
    ++out.classesWithSamples;
  }
  if (out.classesWithSamples > 0) out.average = sum / out.classesWithSamples;
  return out;
}

void checkSquare(const Eigen::MatrixXd& loss, size_t classes) {
  if (loss.rows() != loss.cols() || size_t(loss.rows()) != classes)
    throw std::invalid_argument("loss matrix is " + std::to_string(loss.rows()) + "x" +
                                std::to_string(loss.cols()) + ", expected " +
                                std::to_string(classes) + "x" + std::to_string(classes));
}

}  // namespace

const std::vector<std::string>& standardLossKeys() {
  static const std::vector<std::string> keys{"LD", "LE", "LE2", "LC", "LV", "LA"};
  return keys;
}

Loss gridLoss(const std::string& key, const std::vector<Emotion>& emotions) {
  Loss loss;
  loss.key = key;
  const int n = int(emotions.size());
  loss.matrix.resize(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      loss.matrix(i, j) = lossValue(key, emotions[i], emotions[j]);
  loss.name = lossName(key);
  return loss;
}

std::vector<Loss> gridLosses(const std::vector<Emotion>& emotions) {
  std::vector<Loss> out;
  for (const std::string& key : standardLossKeys())
    out.push_back(gridLoss(key, emotions));
  return out;
}

Loss restrictLoss(const Loss& loss, const std::vector<int>& classes) {
  Loss out;
  out.key = loss.key;
  out.name = loss.name;
  const int n = int(classes.size());
  out.matrix.resize(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      out.matrix(i, j) = loss.matrix(classes[i], classes[j]);
  return out;
}

Eigen::MatrixXd normaliseToMaxOne(const Eigen::MatrixXd& matrix) {
  if (matrix.size() == 0) return matrix;
  const double m = matrix.maxCoeff();
  return m > 0 ? Eigen::MatrixXd(matrix / m) : matrix;
}

RowDistribution rowNormalise(const Eigen::MatrixXd& counts) {
  RowDistribution out;
  out.p = Eigen::MatrixXd::Zero(counts.rows(), counts.cols());
  out.hasSamples.assign(size_t(counts.rows()), false);
  for (Eigen::Index i = 0; i < counts.rows(); ++i) {
    const double sum = counts.row(i).sum();
    if (sum > 0) {
      out.p.row(i) = counts.row(i) / sum;
      out.hasSamples[size_t(i)] = true;
    }
  }
  return out;
}

ExpectedLosses expectedLoss(const RowDistribution& distribution, const Eigen::MatrixXd& loss) {
  checkSquare(loss, distribution.hasSamples.size());
  std::vector<double> values(distribution.hasSamples.size(), kNaN);
  for (size_t i = 0; i < values.size(); ++i)
    if (distribution.hasSamples[i])
      values[i] = loss.row(Eigen::Index(i)).dot(distribution.p.row(Eigen::Index(i)));
  return finish(std::move(values), distribution.hasSamples);
}

ExpectedLosses classFrequencyBaseline(const Eigen::VectorXd& classCounts,
                                      const Eigen::MatrixXd& loss,
                                      const std::vector<bool>& hasSamples) {
  checkSquare(loss, hasSamples.size());
  const double total = classCounts.sum();
  std::vector<double> values(hasSamples.size(), kNaN);
  if (total > 0 && size_t(classCounts.size()) == hasSamples.size()) {
    const Eigen::VectorXd frequency = classCounts / total;
    for (size_t i = 0; i < values.size(); ++i)
      values[i] = loss.row(Eigen::Index(i)).dot(frequency);
  }
  return finish(std::move(values), hasSamples);
}

ExpectedLosses chanceBaseline(const Eigen::MatrixXd& loss, const std::vector<bool>& hasSamples) {
  checkSquare(loss, hasSamples.size());
  std::vector<double> values(hasSamples.size(), kNaN);
  for (size_t i = 0; i < values.size(); ++i)
    values[i] = loss.row(Eigen::Index(i)).mean();
  return finish(std::move(values), hasSamples);
}

ExpectedLosses worstCaseBaseline(const Eigen::MatrixXd& loss, const std::vector<bool>& hasSamples) {
  checkSquare(loss, hasSamples.size());
  std::vector<double> values(hasSamples.size(), kNaN);
  for (size_t i = 0; i < values.size(); ++i)
    values[i] = loss.row(Eigen::Index(i)).maxCoeff();
  return finish(std::move(values), hasSamples);
}

LossTable lossTable(const Loss& loss, const RowDistribution& distribution,
                    const Eigen::VectorXd& classCounts) {
  LossTable t;
  t.key = loss.key;
  t.name = loss.name;
  t.classifier = expectedLoss(distribution, loss.matrix);
  t.classFrequency = classFrequencyBaseline(classCounts, loss.matrix, distribution.hasSamples);
  t.chance = chanceBaseline(loss.matrix, distribution.hasSamples);
  t.worstCase = worstCaseBaseline(loss.matrix, distribution.hasSamples);
  return t;
}

std::vector<LossTable> lossTables(const std::vector<Loss>& losses,
                                  const RowDistribution& distribution,
                                  const Eigen::VectorXd& classCounts) {
  std::vector<LossTable> out;
  for (const Loss& loss : losses)
    out.push_back(lossTable(loss, distribution, classCounts));
  return out;
}

std::vector<NearMiss> nearMissAnalysis(const std::vector<LossTable>& tables) {
  const LossTable* discrete = nullptr;
  for (const LossTable& t : tables)
    if (t.key == "LD") discrete = &t;
  if (!discrete) throw std::invalid_argument("near-miss analysis needs the LD table");
  const size_t n = discrete->classifier.perClass.size();
  auto decrease = [](double ld, double lx) { return 100.0 * (ld - lx) / ld; };
  std::vector<NearMiss> out;
  for (const LossTable& t : tables) {
    if (&t == discrete) continue;
    NearMiss m;
    m.key = t.key;
    m.classifierDecrease.assign(n, kNaN);
    m.classFrequencyDecrease.assign(n, kNaN);
    m.bar.assign(n, kNaN);
    m.defined.assign(n, false);
    for (size_t i = 0; i < n; ++i) {
      const double ldRf = discrete->classifier.perClass[i];
      const double ldCf = discrete->classFrequency.perClass[i];
      if (ldCf > 0) m.classFrequencyDecrease[i] = decrease(ldCf, t.classFrequency.perClass[i]);
      // NaN compares false: a class without samples stays undefined.
      if (ldRf > 0) {
        m.classifierDecrease[i] = decrease(ldRf, t.classifier.perClass[i]);
        if (ldCf > 0) {
          m.bar[i] = m.classifierDecrease[i] - m.classFrequencyDecrease[i];
          m.defined[i] = true;
        }
      }
    }
    out.push_back(std::move(m));
  }
  return out;
}

ConfusionGrid confusionGrid(const RowDistribution& distribution,
                            const std::vector<Emotion>& emotions, std::string title) {
  ConfusionGrid g;
  g.title = std::move(title);
  g.cells.setConstant(kNaN);
  auto onGrid = [](const Emotion& e) {
    return std::abs(e.valence) <= 1 && std::abs(e.arousal) <= 1;
  };
  for (size_t i = 0; i < emotions.size(); ++i) {
    if (!distribution.hasSamples[i] || !onGrid(emotions[i])) continue;
    for (size_t j = 0; j < emotions.size(); ++j) {
      if (!onGrid(emotions[j])) continue;
      g.cells(3 * gridRow(emotions[i]) + gridRow(emotions[j]),
              3 * gridCol(emotions[i]) + gridCol(emotions[j])) =
          distribution.p(Eigen::Index(i), Eigen::Index(j));
    }
  }
  return g;
}

ConfusionGrid perfectConfusionGrid(const std::vector<Emotion>& emotions) {
  RowDistribution perfect;
  const Eigen::Index n = Eigen::Index(emotions.size());
  perfect.p = Eigen::MatrixXd::Identity(n, n);
  perfect.hasSamples.assign(emotions.size(), true);
  return confusionGrid(perfect, emotions, "perfect classifier");
}

ConfusionEvaluation evaluateConfusion(const Eigen::MatrixXd& counts,
                                      const std::vector<Loss>& losses,
                                      const std::vector<Emotion>& emotions) {
  if (counts.rows() != counts.cols() || size_t(counts.rows()) != emotions.size())
    throw std::invalid_argument("confusion matrix does not match the emotion count");
  ConfusionEvaluation ev;
  ev.emotions = emotions;
  ev.confusion = counts;
  ev.samples = counts.rowwise().sum();
  const double total = counts.sum();
  if (total > 0) ev.accuracy = counts.trace() / total;
  ev.classAccuracy.assign(emotions.size(), kNaN);
  for (Eigen::Index i = 0; i < counts.rows(); ++i)
    if (ev.samples(i) > 0) ev.classAccuracy[size_t(i)] = counts(i, i) / ev.samples(i);
  const RowDistribution distribution = rowNormalise(counts);
  ev.tables = lossTables(losses, distribution, ev.samples);
  bool hasDiscrete = false;
  for (const LossTable& t : ev.tables)
    hasDiscrete |= t.key == "LD";
  if (hasDiscrete) ev.nearMiss = nearMissAnalysis(ev.tables);
  ev.grid = confusionGrid(distribution, emotions, "confusion");
  return ev;
}

}  // namespace ta
