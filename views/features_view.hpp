#pragma once
// The Features view: why recognition succeeds or fails. Sorted feature importance (permutation,
// coloured by sensor group) for the emotion or the gesture recogniser; the selected feature's
// distribution per emotion (affect-grid order) and per gesture; accuracy per participant with
// the pooled figure marked (click: the FSR map shows that participant's trials); importance per
// participant; two chosen features against each other, coloured by class (hover: the trial; click:
// it opens in the FSR map); the per-class table of every recogniser.
#include <vector>

#include "views/ablation_panel.hpp"
#include "views/context.hpp"
#include "views/feature_scatter.hpp"

namespace ta::views {

class FeaturesView {
 public:
  void draw(const ViewContext& ctx);

  // The scatter as last drawn: its points and their screen positions (tests click them).
  const FeatureScatter& scatter() const { return scatter_; }
  const std::vector<ImVec2>& scatterScreen() const { return scatterScreen_; }

 private:
  void drawScatter(const ViewContext& ctx, const Analysis& a, int feature, float width,
                   float height);
  void drawFeatureImportance(const ViewContext& ctx, Canvas& canvas, const FeatureImportance& imp,
                             const std::vector<FeatureInfo>& features, ImVec2 min, ImVec2 max,
                             int rows, int feature, bool gestures);
  void drawEveryFeature(const ViewContext& ctx, const FeatureImportance& imp,
                        const std::vector<FeatureInfo>& features, ImVec2 size, int feature,
                        bool gestures);
  void drawGroupedImportance(const ViewContext& ctx, Canvas& canvas, const FeatureImportance& imp,
                             const std::vector<FeatureInfo>& features, ImVec2 min, ImVec2 max,
                             int rows, bool gestures);
  void drawTables(const ViewContext& ctx, const Analysis& a, float width, float height);
  const RecogniserMetrics* drawRecogniserChoice(const Explanation& e, float width);
  void drawClassTable(const Analysis& a, float width);
  void drawParticipantImportance(const Analysis& a, float width, float height, float scale,
                                 bool screenshot);

  bool gestures_ = false;  // importance of the gesture recogniser instead of the affect one
  int feature_ = -1;       // selected feature column (-1: the most important)
  // The importance chart's bars (the bars menu, in its order).
  enum Bars { kTopFeatures, kBySensor, kByStatistic, kEveryFeature };
  int bars_ = kTopFeatures;
  int recogniser_ = 0;                 // index into explanation.recognisers for the table
  int scatterX_ = -1, scatterY_ = -1;  // the scatter's features (-1: selected, next most important)
  AblationPanel ablation_;
  FeatureScatter scatter_;
  std::vector<ImVec2> scatterScreen_;
};

}  // namespace ta::views
