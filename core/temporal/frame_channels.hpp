#pragma once
// The per-frame channels a temporal model reads (docs/haart.md#temporal-model): a few signals of
// every frame of a pressure grid, in time order, so that the motion between frames is kept. A
// pure function of one trial's frames: nothing is fitted here.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/study.hpp"

namespace ta {

// channels x frames, one row per channel (frameChannelNames() order).
using ChannelSeries = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// "sum", "area", "max", "cx", "cy", "flux", "spread", "d_sum", "d_cx", "d_cy", and the sums of the
// four quadrants of the grid "q00", "q01", "q10", "q11" (row half, column half).
const std::vector<std::string>& frameChannelNames();

// The channels of every frame of t (grid shape from the layout; a non-grid layout is one row of
// taxels). The centroid (column/row units) is held at its last value while the frame is empty;
// the first differences start at 0.
ChannelSeries frameChannels(const Trial& t, const SensorLayout& layout);

}  // namespace ta
