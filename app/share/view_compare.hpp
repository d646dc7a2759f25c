#pragma once
// `touchaffect screenshot --compare EXPECTED_DIR`: each rendered view against the PNG of the same
// name in EXPECTED_DIR (io/image_compare.hpp: per-pixel, a channel threshold and a tolerated
// fraction of changed pixels). A diff image per changed view (OUT/NAME.diff.png) and a JSON
// summary (OUT/compare.json, docs/ci.md) are written; the caller fails when a view changed.
#include <string>
#include <vector>

namespace ta::app {

struct ViewCompareOptions {
  std::string expectedDir;
  std::string outDir;
  double tolerance = 0.0005;  // fraction of pixels allowed to change
  int channelThreshold = 24;  // a pixel changed when a channel moved by more than this
};

struct ViewCompareResult {
  int compared = 0;
  std::vector<std::string> changed;  // view names (a missing expected image counts as changed)
  std::string summaryPath;           // OUT/compare.json
  std::vector<std::string> diffFiles;
};

// The files this writes for `views`, so the command can check them before any work.
std::vector<std::string> compareOutputs(const std::string& outDir,
                                        const std::vector<std::string>& views);

// `rendered` are the PNG files just written (OUT/NAME.png), in order.
ViewCompareResult compareViews(const std::vector<std::string>& rendered,
                               const ViewCompareOptions& options);

}  // namespace ta::app
