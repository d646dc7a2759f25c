#pragma once
// The GUI's Compare tab (docs/learners.md#compare): the chosen learners cross-validated under the
// same protocol and folds on a worker thread, on demand, with progress (the learner running and
// its share of splits) and Cancel; the finished comparison drawn by views/compare_view. Hook into
// the app with a member `ComparePanel compare_;` and, in a tab:
// `compare_.draw(study, analysis, options, scale);` (UI thread only).
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "app/gui/background_job.hpp"
#include "core/evaluation/analysis.hpp"
#include "core/progress.hpp"
#include "views/compare_view.hpp"

namespace ta::app {

class ComparePanel {
 public:
  struct Settings {
    std::vector<LearnerKind> learners = allLearners();  // the forest first: the reference
    bool tune = false;     // hyper-parameters by inner CV (slower) or the libraries' defaults
    bool gesture = false;  // compare the gesture recognisers instead of the emotion ones
  };

  ComparePanel();
  ~ComparePanel();  // cancels and joins a run
  void draw(const std::shared_ptr<const Study>& study,
            const std::shared_ptr<const Analysis>& analysis, const AnalysisOptions& options,
            float scale);

  // Runs the comparison in the background on `study` with the analysis' protocol options (folds,
  // seed, trees, threads): on `features` when given (one row per trial, extracted with
  // options.features), else extracted first.
  void start(std::shared_ptr<const Study> study, std::shared_ptr<const FeatureMatrix> features,
             const AnalysisOptions& options);
  void wait();  // until a run ends (headless rendering, tests)
  void cancel();
  bool running() const { return job_.running(); }
  double fraction();          // of the current or last run (UI thread)
  std::string stage() const;  // e.g. "2/5 xgboost"
  std::shared_ptr<const views::CompareSnapshot> result() const;
  void show(std::shared_ptr<const views::CompareSnapshot> snapshot);  // a comparison made elsewhere
  std::string message() const;
  Settings& settings() { return settings_; }

 private:
  void run(const Study& study, std::shared_ptr<const FeatureMatrix> features,
           const AnalysisOptions& options, const Settings& settings, Progress& progress);
  void drawControls(const std::shared_ptr<const Study>& study,
                    const std::shared_ptr<const Analysis>& analysis, const AnalysisOptions& options,
                    float scale);

  Settings settings_;
  int seenStage_ = 0;  // fraction(): the stage seen last and its first count
  int64_t stageBase_ = 0;
  mutable std::mutex mutex_;  // guards result_
  std::shared_ptr<const views::CompareSnapshot> result_;
  BackgroundJob job_;  // last: joined before the members its run writes go
};

}  // namespace ta::app
