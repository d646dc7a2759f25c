#include "io/report_ablation.hpp"

#include <cmath>

#include "io/report_csv.hpp"
#include "io/report_json.hpp"
#include "io/report_significance.hpp"

namespace ta::io {

using json = nlohmann::ordered_json;

const char* ablationTargetName(AblationTarget target) {
  return target == AblationTarget::Affect ? "affect" : "gestures";
}

json ablationJson(const std::vector<AblationResult>& results,
                  const std::vector<std::string>& participantIds) {
  json out = json::array();
  for (const AblationResult& r : results) {
    json per = json::array();
    for (size_t p = 0; p < r.fullPerParticipant.size(); ++p)
      if (std::isfinite(r.fullPerParticipant[p]) || std::isfinite(r.ablatedPerParticipant[p]))
        per.push_back(
            {{"participant", p < participantIds.size() ? participantIds[p] : std::to_string(p)},
             {"full", number(r.fullPerParticipant[p])},
             {"ablated", number(r.ablatedPerParticipant[p])}});
    out.push_back({{"key", r.key},
                   {"left_out", r.title},
                   {"recogniser", ablationTargetName(r.target)},
                   {"features_kept", r.featuresKept},
                   {"features_dropped", r.featuresDropped},
                   {"full_accuracy", number(r.fullAccuracy)},
                   {"ablated_accuracy", number(r.ablatedAccuracy)},
                   {"change", comparisonJson(r.change)},
                   {"seconds", r.seconds},
                   {"per_participant", std::move(per)}});
  }
  return out;
}

std::string ablationCsv(const std::vector<AblationResult>& results) {
  std::string out =
      "key,left_out,recogniser,features_kept,features_dropped,full_accuracy,ablated_accuracy,"
      "mean_change,change_lower,change_upper,p_value,participants,worse,better\n";
  for (const AblationResult& r : results) {
    const PairedComparison& c = r.change;
    out += r.key + "," + csvText(r.title) + "," + ablationTargetName(r.target) + "," +
           std::to_string(r.featuresKept) + "," + std::to_string(r.featuresDropped) + "," +
           csvNumber(r.fullAccuracy) + "," + csvNumber(r.ablatedAccuracy) + "," +
           csvNumber(c.meanDifference) + "," + csvNumber(c.difference.lower) + "," +
           csvNumber(c.difference.upper) + "," + csvNumber(c.pValue) + "," +
           std::to_string(c.participants) + "," + std::to_string(c.negative) + "," +
           std::to_string(c.positive) + "\n";
  }
  return out;
}

}  // namespace ta::io
