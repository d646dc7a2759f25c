#include "app/share/view_compare.hpp"

#include <filesystem>
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "io/image_compare.hpp"
#include "io/png.hpp"

namespace ta::app {
namespace {

namespace fs = std::filesystem;

std::string diffPath(const std::string& outDir, const std::string& view) {
  return (fs::path(outDir) / (view + ".diff.png")).string();
}

// One view's entry of the summary; adds the view to `result` when it changed.
nlohmann::ordered_json compareOne(const std::string& rendered, const ViewCompareOptions& o,
                                  ViewCompareResult& result) {
  const std::string view = fs::path(rendered).stem().string();
  const fs::path expectedPath = fs::path(o.expectedDir) / (view + ".png");
  nlohmann::ordered_json entry = {{"view", view}, {"expected", expectedPath.string()}};
  ++result.compared;
  if (!fs::exists(expectedPath)) {
    entry["status"] = "no_expected_image";
    result.changed.push_back(view);
    return entry;
  }
  const io::ImageComparison c = io::compareImages(io::readPng(expectedPath.string()),
                                                  io::readPng(rendered), o.channelThreshold);
  const bool changed = c.changedFraction > o.tolerance;
  entry["status"] = changed ? "changed" : "unchanged";
  entry["same_size"] = c.sameSize;
  entry["changed_pixels"] = c.changedPixels;
  entry["changed_fraction"] = c.changedFraction;
  entry["max_channel_delta"] = c.maxChannelDelta;
  entry["mean_channel_delta"] = c.meanChannelDelta;
  entry["diff"] = nullptr;
  if (changed) {
    const std::string diff = diffPath(o.outDir, view);
    io::writePng(diff, c.diff);
    entry["diff"] = diff;
    result.diffFiles.push_back(diff);
    result.changed.push_back(view);
  }
  return entry;
}

}  // namespace

std::vector<std::string> compareOutputs(const std::string& outDir,
                                        const std::vector<std::string>& views) {
  std::vector<std::string> files = {(fs::path(outDir) / "compare.json").string()};
  for (const std::string& v : views)
    files.push_back(diffPath(outDir, v));
  return files;
}

ViewCompareResult compareViews(const std::vector<std::string>& rendered,
                               const ViewCompareOptions& o) {
  if (!fs::is_directory(o.expectedDir))
    throw InputError(o.expectedDir, "a directory of expected PNG images (--compare)");
  ViewCompareResult result;
  nlohmann::ordered_json views = nlohmann::ordered_json::array();
  for (const std::string& file : rendered) {
    // A diff left by an earlier run must not outlive the change it showed.
    std::error_code ec;
    fs::remove(diffPath(o.outDir, fs::path(file).stem().string()), ec);
    views.push_back(compareOne(file, o, result));
  }
  const nlohmann::ordered_json summary = {{"schema", "touchaffect.screenshot_compare"},
                                          {"schema_version", 1},
                                          {"expected_dir", o.expectedDir},
                                          {"measure", "per_pixel_max_channel_delta"},
                                          {"channel_threshold", o.channelThreshold},
                                          {"tolerance_fraction", o.tolerance},
                                          {"compared", result.compared},
                                          {"changed", result.changed},
                                          {"views", views}};
  result.summaryPath = (fs::path(o.outDir) / "compare.json").string();
  io::writeFileAtomically(result.summaryPath, summary.dump(2) + "\n");
  return result;
}

}  // namespace ta::app
