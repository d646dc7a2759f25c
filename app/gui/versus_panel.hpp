#pragma once
// The Uncertainty tab's "Compare..." panel (docs/app.md, the views): an emotion subset (a preset
// or any emotions by checkboxes, in affect-grid order) or a learner from the learner menu, run on
// a worker thread against the analysis on screen with progress and Cancel, and its paired
// comparison over participants drawn by views/versus_view. The numbers are the report's
// (`report --versus-subset`, `--versus-learner`): the same core/evaluation/versus run with the
// analysis' own significance options. Hook: a member `VersusPanel versus_;` and, in the tab,
// `versus_.draw(ctx);` (UI thread only).
#include <imgui.h>

#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "app/gui/background_job.hpp"
#include "views/context.hpp"
#include "views/versus_view.hpp"

namespace ta::app {

// What to compare the analysis' pooled recogniser with: one of the two.
struct VersusRequest {
  std::optional<EmotionSubset> subset;   // retrained on the subset's own trials
  std::optional<LearnerChoice> learner;  // another learner on the same folds
};

// Runs `request` against `analysis` (computed from `study`) exactly as the report does and
// packages the result for the view. Progress: the trees as they grow; throws Cancelled,
// InputError (the run cannot be made on this study).
std::shared_ptr<const views::VersusSnapshot> runVersus(const Study& study, const Analysis& analysis,
                                                       const VersusRequest& request,
                                                       Progress* progress = nullptr);

class VersusPanel {
 public:
  VersusPanel();
  ~VersusPanel();  // cancels and joins a run
  void draw(const views::ViewContext& ctx);

  // Starts `request` in the background on the analysis (ignored while a run is going on).
  void start(std::shared_ptr<const Study> study, std::shared_ptr<const Analysis> analysis,
             VersusRequest request);
  void wait();  // until a run ends (headless rendering, tests)
  void cancel();
  bool running() const { return job_.running(); }
  double fraction() const;  // of the current or last run
  std::shared_ptr<const views::VersusSnapshot> result() const;
  // Shows a comparison made elsewhere (the headless export) as made on `study`.
  void show(std::shared_ptr<const views::VersusSnapshot> snapshot,
            std::shared_ptr<const Study> study);
  std::string message() const;
  // The shown comparison no longer matches what is on screen: another study, an analysis with
  // settings that give other results, or settings in the sidebar changed (ctx.stale).
  bool stale(const views::ViewContext& ctx) const;
  // Where a control was drawn in the last frame (its centre, screen pixels): "header", "run",
  // "cancel", a preset's name ("positive valence"). Tests click them.
  std::optional<ImVec2> controlAt(const std::string& name) const;

 private:
  void drawControls(const views::ViewContext& ctx);
  void drawSubsetChoice(const Study& study);
  void drawRunControls(const views::ViewContext& ctx);
  std::optional<VersusRequest> chosenRequest(const Study& study, std::string& why) const;
  void noteControl(const std::string& name);

  bool open_ = false;  // the header
  bool learnerMode_ = false;
  std::vector<bool> chosen_;  // by study emotion index
  int learner_ = 1;           // index into allLearners()
  std::map<std::string, ImVec2> controls_;
  mutable std::mutex mutex_;  // guards the members below
  std::shared_ptr<const views::VersusSnapshot> result_;
  std::weak_ptr<const Study> resultStudy_;
  BackgroundJob job_;  // last: joined before the members its run writes go
};

}  // namespace ta::app
