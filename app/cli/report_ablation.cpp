#include "app/cli/report_ablation.hpp"

#include <cmath>

#include "app/cli/text_format.hpp"
#include "core/error.hpp"

namespace ta::app {

std::vector<FeatureGroupMask> ablationMasks(const std::vector<FeatureInfo>& features,
                                            const std::vector<std::string>& names) {
  const std::vector<FeatureGroupMask> groups = ablationGroups(features);
  std::vector<FeatureGroupMask> out;
  auto add = [&](const FeatureGroupMask& m) {
    for (const FeatureGroupMask& o : out)
      if (o.key == m.key) return;
    out.push_back(m);
  };
  for (const std::string& name : names) {
    if (name == "all" || name == "groups") {
      for (const FeatureGroupMask& m : groups)
        if (name == "all" || m.key.rfind("group:", 0) == 0) add(m);
      continue;
    }
    bool found = false;
    for (const std::string& key : {name, "group:" + name, "statistic:" + name})
      for (const FeatureGroupMask& m : groups)
        if (!found && m.key == key) add(m), found = true;
    if (!found) add(ablationGroup(features, name));  // throws, naming the known keys
  }
  return out;
}

std::string renderAblation(const std::vector<AblationResult>& results) {
  std::string out = heading("Ablation: retrained without a feature group (same folds)");
  out += fmt("%-28s %-9s %5s %8s %9s %8s %17s %8s %7s\n", "left out", "recogniser", "kept", "full",
             "without", "change", "95% interval", "p", "worse");
  for (const AblationResult& r : results) {
    const PairedComparison& c = r.change;
    out += fmt("%-28s %-10s %4d %7.1f%% %8.1f%% %+7.1f  [%+6.1f, %+6.1f] %8.3g %3d/%d\n",
               r.title.c_str(), r.target == AblationTarget::Affect ? "affect" : "gestures",
               r.featuresKept, 100 * r.fullAccuracy, 100 * r.ablatedAccuracy,
               100 * c.meanDifference, 100 * c.difference.lower, 100 * c.difference.upper, c.pValue,
               c.negative, c.participants);
  }
  out +=
      "change: mean over participants of their accuracy without the group minus with it "
      "(points); worse: participants who lost accuracy.\n";
  return out;
}

}  // namespace ta::app
