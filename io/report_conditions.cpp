#include "io/report_conditions.hpp"

#include <cmath>

#include "io/report_csv.hpp"

namespace ta::io {
namespace {

using json = nlohmann::ordered_json;

json accuracy(double v) {
  return std::isfinite(v) ? json(v) : json(nullptr);
}

}  // namespace

json conditionsJson(const Analysis& a) {
  json out = json::array();
  for (const ConditionBreakdown& b : a.byCondition) {
    json values = json::array();
    for (const ConditionValueResult& v : b.values)
      values.push_back({{"value", v.value},
                        {"samples", v.samples},
                        {"affect_pooled", accuracy(v.affectPooled)},
                        {"affect_individual", accuracy(v.affectIndividual)},
                        {"gesture_pooled", accuracy(v.gesturePooled)}});
    out.push_back({{"column", b.column}, {"values", std::move(values)}});
  }
  return out;
}

std::vector<std::pair<std::string, std::string>> conditionsCsvTables(const Analysis& a) {
  if (a.byCondition.empty()) return {};
  std::string csv = "column,value,samples,affect_pooled,affect_individual,gesture_pooled\n";
  for (const ConditionBreakdown& b : a.byCondition)
    for (const ConditionValueResult& v : b.values)
      csv += csvText(b.column) + "," + csvText(v.value) + "," + std::to_string(v.samples) + "," +
             csvNumber(v.affectPooled) + "," + csvNumber(v.affectIndividual) + "," +
             csvNumber(v.gesturePooled) + "\n";
  return {{"by_condition.csv", csv}};
}

}  // namespace ta::io
