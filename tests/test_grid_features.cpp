// Grid features on hand-built 10x10 trials whose values can be worked out by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>

#include "core/features/features.hpp"
#include "core/features/grid_features.hpp"

namespace ta {
namespace {

Study gridStudy(int rows = 10, int cols = 10) {
  Study s;
  s.layout.gridRows = rows;
  s.layout.gridCols = cols;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c)
      s.layout.pressure.push_back({"r" + std::to_string(r) + "c" + std::to_string(c), "grid",
                                   Eigen::Vector3f(float(c), float(rows - 1 - r), 0)});
  s.gestures = {"a", "b"};
  s.participants = {"P1"};
  return s;
}

Trial emptyTrial(const Study& s, int frames) {
  Trial t;
  t.id = "t" + std::to_string(frames);
  t.participant = 0;
  t.gesture = 0;
  t.sampleRate = 54;
  t.pressure = SignalMatrix::Zero(frames, s.layout.channelCount());
  return t;
}

std::map<std::string, float> featuresByName(const Trial& t, const Study& s,
                                            const FeatureOptions& o = {}) {
  const auto names = gridFeatureNames(s, o);
  std::vector<float> v(names.size() + 1, -12345.0f);
  appendGridFeatures(t, s, o, v.data());
  EXPECT_FLOAT_EQ(v.back(), -12345.0f) << "wrote past gridFeatureCount";
  std::map<std::string, float> m;
  for (size_t i = 0; i < names.size(); ++i) {
    EXPECT_TRUE(std::isfinite(v[i])) << names[i];
    EXPECT_NE(v[i], -12345.0f) << names[i] << " was not written";
    m[names[i]] = v[i];
  }
  return m;
}

TEST(GridFeatures, NamesMatchCountAndAreUnique) {
  const Study s = gridStudy();
  const FeatureOptions o;
  const auto names = gridFeatureNames(s, o);
  ASSERT_EQ(int(names.size()), gridFeatureCount(s, o));
  std::set<std::string> unique(names.begin(), names.end());
  EXPECT_EQ(unique.size(), names.size());
  EXPECT_EQ(names[0], "grid_sum_mean");
  EXPECT_EQ(names[7], "grid_sum_fft_peak_hz");
}

TEST(GridFeatures, StaticPressAtOneTaxel) {
  const Study s = gridStudy();
  Trial t = emptyTrial(s, 20);
  t.pressure.col(2 * 10 + 3).setConstant(100.0f);  // row 2, column 3
  const auto f = featuresByName(t, s);
  EXPECT_FLOAT_EQ(f.at("grid_sum_mean"), 100);
  EXPECT_FLOAT_EQ(f.at("grid_sum_var"), 0);
  EXPECT_FLOAT_EQ(f.at("grid_area_mean"), 1);
  EXPECT_FLOAT_EQ(f.at("grid_max_max"), 100);
  EXPECT_FLOAT_EQ(f.at("grid_cx_mean"), 3);
  EXPECT_FLOAT_EQ(f.at("grid_cy_mean"), 2);
  EXPECT_FLOAT_EQ(f.at("grid_speed_max"), 0);
  EXPECT_FLOAT_EQ(f.at("grid_flux_max"), 0);
  EXPECT_FLOAT_EQ(f.at("grid_spread_max"), 0);
  EXPECT_FLOAT_EQ(f.at("grid_loc_cx"), 3);
  EXPECT_FLOAT_EQ(f.at("grid_loc_cy"), 2);
  EXPECT_FLOAT_EQ(f.at("grid_taxels_active"), 1);
  EXPECT_FLOAT_EQ(f.at("grid_taxels_touched"), 1);
  // Constant pressure has no dynamic part: the baseline removes it entirely.
  EXPECT_FLOAT_EQ(f.at("grid_dsum_max"), 0);
  EXPECT_FLOAT_EQ(f.at("grid_events20_rate_hz"), 0);
  EXPECT_FLOAT_EQ(f.at("grid_sum_cv"), 0);
}

TEST(GridFeatures, ContactMovingOneColumnPerFrame) {
  const Study s = gridStudy();
  Trial t = emptyTrial(s, 10);
  for (int k = 0; k < 10; ++k)
    t.pressure(k, 5 * 10 + k) = 50.0f;  // row 5, column k at frame k
  const auto f = featuresByName(t, s);
  EXPECT_FLOAT_EQ(f.at("grid_cx_min"), 0);
  EXPECT_FLOAT_EQ(f.at("grid_cx_max"), 9);
  EXPECT_FLOAT_EQ(f.at("grid_cy_var"), 0);
  // One taxel per frame at 54 Hz: 54 taxels/s from the second frame on.
  EXPECT_FLOAT_EQ(f.at("grid_vx_max"), 54);
  EXPECT_FLOAT_EQ(f.at("grid_vx_min"), 0);  // frame 0 has no previous frame
  EXPECT_FLOAT_EQ(f.at("grid_vy_max"), 0);
  EXPECT_FLOAT_EQ(f.at("grid_speed_median"), 54);
  // Flux: the old taxel drops by 50 and the new one rises by 50.
  EXPECT_FLOAT_EQ(f.at("grid_flux_max"), 100);
  EXPECT_FLOAT_EQ(f.at("grid_flux_tv"), 100);  // 0 -> 100 once, then constant
  EXPECT_FLOAT_EQ(f.at("grid_sum_mean"), 50);
  EXPECT_FLOAT_EQ(f.at("grid_taxels_touched"), 10);
  EXPECT_FLOAT_EQ(f.at("grid_taxels_active"), 0);  // each taxel's mean is 5 < threshold
  EXPECT_FLOAT_EQ(f.at("grid_path_range_x"), 9);
  EXPECT_FLOAT_EQ(f.at("grid_path_range_y"), 0);
}

TEST(GridFeatures, PatsAreCountedAsContactEvents) {
  const Study s = gridStudy();
  Trial t = emptyTrial(s, 54);  // 1 s
  // Three taps of 6 frames each on a 3x3 patch, starting at frames 5, 23, 41.
  for (int start : {5, 23, 41})
    for (int k = start; k < start + 6; ++k)
      for (int r = 4; r < 7; ++r)
        for (int c = 4; c < 7; ++c)
          t.pressure(k, r * 10 + c) = 200.0f;
  const auto f = featuresByName(t, s);
  EXPECT_FLOAT_EQ(f.at("grid_events20_rate_hz"), 3);
  EXPECT_FLOAT_EQ(f.at("grid_events50_rate_hz"), 3);
  EXPECT_NEAR(f.at("grid_events20_duty"), 18.0 / 54, 1e-6);
  EXPECT_NEAR(f.at("grid_events20_duration_s"), 6.0 / 54, 1e-6);
  EXPECT_FLOAT_EQ(f.at("grid_area_max"), 9);
  // Taps repeat every 18 frames: the dynamic sum's autocorrelation peaks at 1/3 s.
  EXPECT_NEAR(f.at("grid_dsum_acf_lag_s"), 18.0 / 54, 1e-6);
  EXPECT_NEAR(f.at("grid_sum_fft_peak_hz"), 3.0, 1e-6);
}

TEST(GridFeatures, DegenerateTrialsGiveFiniteValues) {
  const Study s = gridStudy();
  for (int frames : {1, 2, 3}) {
    Trial t = emptyTrial(s, frames);
    featuresByName(t, s);
    t.pressure.setConstant(7.0f);
    featuresByName(t, s);
  }
}

TEST(GridFeatures, WorksWithoutGridLayout) {
  Study s = gridStudy(1, 5);
  s.layout.gridRows = s.layout.gridCols = 0;  // plain list of 5 channels -> a 1 x 5 grid
  EXPECT_EQ(gridShapeOf(s).cols, 5);
  Trial t = emptyTrial(s, 4);
  t.pressure.col(4).setConstant(30.0f);
  const auto f = featuresByName(t, s);
  EXPECT_FLOAT_EQ(f.at("grid_cx_mean"), 4);
  EXPECT_FLOAT_EQ(f.at("grid_cy_mean"), 0);
}

TEST(GridFeatures, ExtractFeaturesDispatchesAndIsThreadIndependent) {
  Study s = gridStudy();
  for (int i = 0; i < 12; ++i) {
    Trial t = emptyTrial(s, 30 + i);
    t.id = "trial" + std::to_string(i);
    for (int k = 0; k < t.pressure.rows(); ++k)
      t.pressure(k, (k * 7 + i) % 100) = float(20 + (k * 13 + i * 5) % 90);
    s.trials.push_back(t);
  }
  FeatureOptions o;
  o.set = FeatureSet::Grid;
  o.threads = 1;
  const FeatureMatrix a = extractFeatures(s, o);
  o.threads = 2;
  const FeatureMatrix b = extractFeatures(s, o);
  ASSERT_EQ(a.cols(), gridFeatureCount(s, o));
  EXPECT_EQ(a, b);
  o.set = FeatureSet::PaperAndGrid;
  const FeatureMatrix c = extractFeatures(s, o);
  EXPECT_EQ(c.cols(), 24 + gridFeatureCount(s, o));
  EXPECT_EQ(c.rightCols(a.cols()), a);
  EXPECT_EQ(featureNames(s, o).size(), size_t(c.cols()));
}

}  // namespace
}  // namespace ta
