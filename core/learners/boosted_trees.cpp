#include "core/learners/boosted_trees.hpp"

#include <xgboost/c_api.h>

#include <limits>
#include <stdexcept>
#include <string>

#include "core/learners/learner_bytes.hpp"
#include "core/thread_pool.hpp"

namespace ta {
namespace {

void check(int rc, const char* what) {
  if (rc != 0) throw std::runtime_error(std::string("xgboost: ") + what + ": " + XGBGetLastError());
}

// An XGBoost DMatrix over a row-major float matrix (copied by XGBoost).
class DMatrix {
 public:
  explicit DMatrix(const FeatureMatrix& x) {
    check(XGDMatrixCreateFromMat(x.data(), bst_ulong(x.rows()), bst_ulong(x.cols()),
                                 std::numeric_limits<float>::quiet_NaN(), &handle_),
          "XGDMatrixCreateFromMat");
  }
  ~DMatrix() { XGDMatrixFree(handle_); }
  DMatrix(const DMatrix&) = delete;
  DMatrix& operator=(const DMatrix&) = delete;
  DMatrixHandle get() const { return handle_; }

 private:
  DMatrixHandle handle_ = nullptr;
};

class BoostedTrees final : public Learner {
 public:
  BoostedTrees(const HyperParameters& params, uint64_t seed, int threads)
      : params_(params), seed_(seed), threads_(ThreadPool::resolveThreads(threads)) {}
  ~BoostedTrees() override {
    if (booster_) XGBoosterFree(booster_);
  }

  void fit(const FeatureMatrix& x, const std::vector<int>& labels, int classCount) override {
    if (int64_t(labels.size()) != x.rows() || classCount < 1)
      throw std::invalid_argument("xgboost: labels do not match the rows");
    classes_ = classCount;
    features_ = int(x.cols());
    const DMatrix train(x);
    std::vector<float> y(labels.begin(), labels.end());
    check(XGDMatrixSetFloatInfo(train.get(), "label", y.data(), bst_ulong(y.size())), "labels");
    if (booster_) XGBoosterFree(booster_);
    booster_ = nullptr;
    DMatrixHandle handles[] = {train.get()};
    check(XGBoosterCreate(handles, 1, &booster_), "XGBoosterCreate");
    set("verbosity", "0");
    set("objective", "multi:softprob");
    set("num_class", std::to_string(std::max(2, classCount)));
    set("tree_method", "hist");
    set("max_depth", std::to_string(params_.depth));
    set("eta", std::to_string(params_.eta));
    set("subsample", std::to_string(params_.subsample));
    set("colsample_bytree", std::to_string(params_.colsample));
    set("seed", std::to_string(seed_ & 0x7fffffff));
    set("nthread", std::to_string(threads_));
    for (int round = 0; round < params_.rounds; ++round)
      check(XGBoosterUpdateOneIter(booster_, round, train.get()), "XGBoosterUpdateOneIter");
  }

  Eigen::MatrixXf predictProbabilities(const FeatureMatrix& x) const override {
    if (!booster_) throw std::logic_error("xgboost: predict before fit");
    Eigen::MatrixXf out(x.rows(), classes_);
    if (x.rows() == 0) return out;
    const DMatrix test(x);
    bst_ulong length = 0;
    const float* result = nullptr;
    check(XGBoosterPredict(booster_, test.get(), 0, 0, 0, &length, &result), "XGBoosterPredict");
    const int stride = std::max(2, classes_);
    if (length != bst_ulong(x.rows()) * bst_ulong(stride))
      throw std::runtime_error("xgboost: unexpected prediction size");
    for (Eigen::Index i = 0; i < x.rows(); ++i) {
      for (int k = 0; k < classes_; ++k)
        out(i, k) = result[i * stride + k];
      const float s = out.row(i).sum();
      if (s > 0) out.row(i) /= s;
    }
    return out;
  }

  int featureCount() const override { return features_; }
  int classCount() const override { return classes_; }

  std::string serialize() const override {
    if (!booster_) throw std::logic_error("xgboost: serialize before fit");
    bst_ulong length = 0;
    const char* model = nullptr;
    check(XGBoosterSaveModelToBuffer(booster_, R"({"format": "ubj"})", &length, &model),
          "XGBoosterSaveModelToBuffer");
    bytes::Writer out;
    out.put(uint32_t(classes_));
    out.put(uint32_t(features_));
    out.putArray(model, size_t(length));
    out.put(checksum(model, size_t(length)));
    return out.take();
  }

  void restore(const std::string& bytes, const std::string& source) {
    bytes::Reader in(bytes, source);
    classes_ = int(in.count("classes", 1, 1 << 16));
    features_ = int(in.count("features", 1, 1 << 20));
    const std::vector<char> model = in.getArray<char>("booster");
    // XGBoost's own parser reads past the end of some damaged models (ASan finds it), so a
    // damaged booster must be refused before XGBoost sees it.
    if (in.get<uint64_t>("booster checksum") != checksum(model.data(), model.size()))
      in.fail("booster", "an XGBoost model whose checksum matches (the model is damaged)");
    in.finish("booster");
    check(XGBoosterCreate(nullptr, 0, &booster_), "XGBoosterCreate");
    if (XGBoosterLoadModelFromBuffer(booster_, model.data(), bst_ulong(model.size())) != 0)
      in.fail("booster", std::string("an XGBoost model (") + XGBGetLastError() + ")");
    set("nthread", std::to_string(threads_));
    bst_ulong columns = 0;
    check(XGBoosterGetNumFeature(booster_, &columns), "XGBoosterGetNumFeature");
    if (columns != bst_ulong(features_))
      in.fail("booster", "a booster on " + std::to_string(features_) + " features, got " +
                             std::to_string(columns));
    probeClasses(in);
  }

 private:
  // FNV-1a over the booster's bytes.
  static uint64_t checksum(const char* data, size_t n) {
    uint64_t h = 14695981039346656037ull;
    for (size_t i = 0; i < n; ++i)
      h = (h ^ uint8_t(data[i])) * 1099511628211ull;
    return h;
  }

  // The stored booster must give one probability per class for a row.
  void probeClasses(const bytes::Reader& in) const {
    const FeatureMatrix row = FeatureMatrix::Zero(1, features_);
    const DMatrix probe(row);
    bst_ulong length = 0;
    const float* result = nullptr;
    if (XGBoosterPredict(booster_, probe.get(), 0, 0, 0, &length, &result) != 0 ||
        length != bst_ulong(std::max(2, classes_)))
      in.fail("booster", "a booster giving " + std::to_string(classes_) + " class probabilities");
  }

  void set(const char* name, const std::string& value) {
    check(XGBoosterSetParam(booster_, name, value.c_str()), name);
  }

  HyperParameters params_;
  uint64_t seed_;
  int threads_;
  int classes_ = 0;
  int features_ = 0;
  BoosterHandle booster_ = nullptr;
};

}  // namespace

std::unique_ptr<Learner> makeBoostedTrees(const HyperParameters& params, uint64_t seed,
                                          int threads) {
  return std::make_unique<BoostedTrees>(params, seed, threads);
}

std::unique_ptr<Learner> restoreBoostedTrees(const std::string& bytes, const std::string& source,
                                             int threads) {
  auto learner = std::make_unique<BoostedTrees>(HyperParameters{}, 0, threads);
  learner->restore(bytes, source);
  return learner;
}

}  // namespace ta
