#include "core/learners/svm.hpp"

#include <libsvm/svm.h>

#include <cmath>
#include <cstdlib>
#include <mutex>
#include <set>
#include <stdexcept>

#include "core/learners/learner_bytes.hpp"

namespace ta {
namespace {

void quiet(const char*) {}

// libsvm draws the folds of its probability calibration from rand(): training holds this lock
// and seeds rand() first, so a fit is the same whatever else runs.
std::mutex& randMutex() {
  static std::mutex m;
  return m;
}

// A fitted libsvm model held in our own arrays. libsvm saves models only as text files (support
// vectors with 8 significant digits, too few for a float), so the fields of svm_model are copied
// out after training and stored exactly; prediction sees an svm_model pointing into these arrays.
struct SvmModel {
  double gamma = 0;
  int classes = 0;                        // libsvm's nr_class (those seen in training)
  std::vector<int32_t> index;             // every support vector's node indices, each ended by -1
  std::vector<double> value;              // the nodes' values
  std::vector<double> coef;               // (classes - 1) x l, row-major
  std::vector<double> rho, probA, probB;  // one per pair of classes (probA/B empty: no model)
  std::vector<int32_t> label, count;      // per class: our label, its number of support vectors
  // The view libsvm reads (bind() sets it up).
  std::vector<svm_node> nodes;
  std::vector<svm_node*> sv;
  std::vector<double*> coefRows;
  svm_model view{};

  int supportVectors() const {
    int l = 0;
    for (int32_t c : count)
      l += c;
    return l;
  }
  static SvmModel copyOf(const svm_model& m);
  void bind();
  void write(bytes::Writer& out) const;
  void read(bytes::Reader& in, int ourClasses, int features);
};

SvmModel SvmModel::copyOf(const svm_model& m) {
  SvmModel s;
  s.gamma = m.param.gamma;
  s.classes = m.nr_class;
  const int pairs = m.nr_class * (m.nr_class - 1) / 2;
  for (int i = 0; i < m.l; ++i) {
    for (const svm_node* n = m.SV[i]; n->index != -1; ++n) {
      s.index.push_back(n->index);
      s.value.push_back(n->value);
    }
    s.index.push_back(-1);
    s.value.push_back(0);
  }
  for (int k = 0; k + 1 < m.nr_class; ++k)
    s.coef.insert(s.coef.end(), m.sv_coef[k], m.sv_coef[k] + m.l);
  s.rho.assign(m.rho, m.rho + pairs);
  if (m.probA && m.probB && pairs > 0) {
    s.probA.assign(m.probA, m.probA + pairs);
    s.probB.assign(m.probB, m.probB + pairs);
  }
  s.label.assign(m.label, m.label + m.nr_class);
  s.count.assign(m.nSV, m.nSV + m.nr_class);
  s.bind();
  return s;
}

void SvmModel::bind() {
  const int l = supportVectors();
  nodes.resize(index.size());
  for (size_t i = 0; i < index.size(); ++i)
    nodes[i] = svm_node{index[i], value[i]};
  sv.clear();
  for (size_t i = 0; i < nodes.size(); ++i)
    if (i == 0 || nodes[i - 1].index == -1) sv.push_back(&nodes[i]);
  sv.resize(size_t(l));
  coefRows.clear();
  for (int k = 0; k + 1 < classes; ++k)
    coefRows.push_back(coef.data() + size_t(k) * size_t(l));
  view = svm_model{};
  view.param.svm_type = C_SVC;
  view.param.kernel_type = RBF;
  view.param.gamma = gamma;
  view.param.probability = probA.empty() ? 0 : 1;
  view.nr_class = classes;
  view.l = l;
  view.SV = sv.data();
  view.sv_coef = coefRows.data();
  view.rho = rho.data();
  view.probA = probA.empty() ? nullptr : probA.data();
  view.probB = probB.empty() ? nullptr : probB.data();
  view.label = label.data();
  view.nSV = count.data();
  view.free_sv = 0;
}

void SvmModel::write(bytes::Writer& out) const {
  out.put(gamma);
  out.put(uint32_t(classes));
  out.putArray(label.data(), label.size());
  out.putArray(count.data(), count.size());
  out.putArray(index.data(), index.size());
  out.putArray(value.data(), value.size());
  out.putArray(coef.data(), coef.size());
  out.putArray(rho.data(), rho.size());
  out.putArray(probA.data(), probA.size());
  out.putArray(probB.data(), probB.size());
}

void SvmModel::read(bytes::Reader& in, int ourClasses, int features) {
  gamma = in.get<double>("gamma");
  if (!(gamma > 0) || !std::isfinite(gamma)) in.fail("gamma", "a finite gamma > 0");
  classes = int(in.count("libsvm classes", 1, ourClasses));
  label = in.getArray<int32_t>("class labels", classes);
  std::set<int32_t> distinct;
  for (int32_t v : label)
    if (v < 0 || v >= ourClasses || !distinct.insert(v).second)
      in.fail("class labels", "distinct labels in 0.." + std::to_string(ourClasses - 1));
  count = in.getArray<int32_t>("support vectors per class", classes);
  int64_t l = 0;
  for (int32_t c : count) {
    if (c < 0) in.fail("support vectors per class", "counts >= 0");
    l += c;
  }
  index = in.getArray<int32_t>("support vector indices");
  value = in.getFiniteArray<double>("support vector values", int64_t(index.size()));
  int64_t ended = 0;
  int32_t previous = 0;
  for (int32_t i : index) {
    if (i == -1) {
      ++ended;
      previous = 0;
    } else if (i <= previous || i > features) {
      in.fail("support vector indices", "increasing indices in 1.." + std::to_string(features));
    } else {
      previous = i;
    }
  }
  if (ended != l || (!index.empty() && index.back() != -1))
    in.fail("support vector indices", std::to_string(l) + " support vectors, each ended by -1");
  const int64_t pairs = int64_t(classes) * (classes - 1) / 2;
  coef = in.getFiniteArray<double>("coefficients", (classes - 1) * l);
  rho = in.getFiniteArray<double>("rho", pairs);
  probA = in.getFiniteArray<double>("probA", -1);
  if (!probA.empty() && int64_t(probA.size()) != pairs)
    in.fail("probA", "none or " + std::to_string(pairs) + " values");
  probB = in.getFiniteArray<double>("probB", int64_t(probA.size()));
  bind();
}

class Svm final : public Learner {
 public:
  Svm(const HyperParameters& params, uint64_t seed) : params_(params), seed_(seed) {}

  void fit(const FeatureMatrix& x, const std::vector<int>& labels, int classCount) override {
    if (int64_t(labels.size()) != x.rows() || x.rows() == 0 || classCount < 1)
      throw std::invalid_argument("svm: labels do not match the rows");
    classes_ = classCount;
    features_ = int(x.cols());
    standardizer_.fit(x);
    const FeatureMatrix z = standardizer_.apply(x);
    const int n = int(z.rows()), p = int(z.cols());
    std::vector<svm_node> nodes(size_t(n) * size_t(p + 1), svm_node{-1, 0.0});
    std::vector<svm_node*> rows(static_cast<size_t>(n));
    std::vector<double> y(static_cast<size_t>(n));
    double sum = 0, sum2 = 0;
    for (int i = 0; i < n; ++i) {
      svm_node* row = &nodes[size_t(i) * size_t(p + 1)];
      for (int j = 0; j < p; ++j) {
        row[j] = svm_node{j + 1, double(z(i, j))};
        sum += z(i, j);
        sum2 += double(z(i, j)) * z(i, j);
      }
      rows[size_t(i)] = row;
      y[size_t(i)] = labels[size_t(i)];
    }
    // scikit-learn's gamma='scale': 1 / (p * variance of all the training values).
    const double count = double(n) * double(p);
    const double var = count > 0 ? sum2 / count - (sum / count) * (sum / count) : 1.0;
    svm_parameter param{};
    param.svm_type = C_SVC;
    param.kernel_type = RBF;
    param.gamma = params_.gammaFactor / (double(std::max(1, p)) * (var > 0 ? var : 1.0));
    param.C = params_.cost;
    param.cache_size = 200;
    param.eps = 1e-3;
    param.shrinking = 1;
    param.probability = 1;
    svm_problem problem{n, y.data(), rows.data()};
    if (const char* why = svm_check_parameter(&problem, &param))
      throw std::invalid_argument(std::string("svm: ") + why);
    std::lock_guard lock(randMutex());
    svm_set_print_string_function(quiet);
    std::srand(unsigned(seed_ ^ (seed_ >> 32)));
    svm_model* trained = svm_train(&problem, &param);
    model_ = SvmModel::copyOf(*trained);
    model_.bind();
    svm_free_and_destroy_model(&trained);
  }

  Eigen::MatrixXf predictProbabilities(const FeatureMatrix& x) const override {
    if (model_.classes == 0) throw std::logic_error("svm: predict before fit");
    const FeatureMatrix z = standardizer_.apply(x);
    const int p = int(z.cols());
    Eigen::MatrixXf out = Eigen::MatrixXf::Zero(z.rows(), classes_);
    if (model_.classes == 1) {  // a single class in training: certain
      out.col(model_.label[0]).setOnes();
      return out;
    }
    std::vector<svm_node> row(size_t(p + 1), svm_node{-1, 0.0});
    std::vector<double> estimates(size_t(model_.classes), 0.0);
    const bool probabilistic = svm_check_probability_model(&model_.view) != 0;
    for (Eigen::Index i = 0; i < z.rows(); ++i) {
      for (int j = 0; j < p; ++j)
        row[size_t(j)] = svm_node{j + 1, double(z(i, j))};
      if (probabilistic) {
        svm_predict_probability(&model_.view, row.data(), estimates.data());
        for (int k = 0; k < model_.classes; ++k)
          out(i, model_.label[size_t(k)]) = float(estimates[size_t(k)]);
      } else {
        out(i, int(svm_predict(&model_.view, row.data()))) = 1;
      }
    }
    return out;
  }

  int featureCount() const override { return features_; }
  int classCount() const override { return classes_; }

  std::string serialize() const override {
    if (model_.classes == 0) throw std::logic_error("svm: serialize before fit");
    bytes::Writer out;
    out.put(uint32_t(classes_));
    out.put(uint32_t(features_));
    standardizer_.write(out);
    model_.write(out);
    return out.take();
  }

  void restore(const std::string& bytes, const std::string& source) {
    bytes::Reader in(bytes, source);
    classes_ = int(in.count("classes", 1, 1 << 16));
    features_ = int(in.count("features", 1, 1 << 20));
    standardizer_.read(in, features_);
    model_.read(in, classes_, features_);
    in.finish("svm");
  }

 private:
  HyperParameters params_;
  uint64_t seed_;
  int classes_ = 0;
  int features_ = 0;
  Standardizer standardizer_;
  SvmModel model_;
};

}  // namespace

std::unique_ptr<Learner> makeSvm(const HyperParameters& params, uint64_t seed) {
  return std::make_unique<Svm>(params, seed);
}

std::unique_ptr<Learner> restoreSvm(const std::string& bytes, const std::string& source) {
  auto learner = std::make_unique<Svm>(HyperParameters{}, 0);
  learner->restore(bytes, source);
  return learner;
}

}  // namespace ta
