#include "app/cli/report_conditions_text.hpp"

#include <algorithm>
#include <cmath>

#include "app/cli/text_format.hpp"

namespace ta::app {
namespace {

std::string percent(double v) {
  return std::isfinite(v) ? fmt("%9.1f%%", 100.0 * v) : fmt("%10s", "-");
}

}  // namespace

std::string renderConditions(const Analysis& a) {
  if (a.byCondition.empty()) return "";
  std::string out = heading("Accuracy by condition");
  out +=
      "Out-of-fold accuracy of each recogniser on the trials of each value of each condition\n"
      "column (\"-\": trials without the column).\n";
  for (const ConditionBreakdown& b : a.byCondition) {
    size_t width = b.column.size();
    for (const ConditionValueResult& v : b.values)
      width = std::max(width, v.value.size());
    width = std::min<size_t>(width, 40);
    out += "\n" +
           fmt("%-*s %8s %10s %10s %10s", int(width), b.column.c_str(), "trials", "affect",
               "affect", "gesture") +
           "\n" + fmt("%-*s %8s %10s %10s %10s", int(width), "", "", "pooled", "indiv.", "pooled") +
           "\n";
    for (const ConditionValueResult& v : b.values)
      out += fmt("%-*.*s %8d", int(width), int(width), v.value.c_str(), v.samples) +
             percent(v.affectPooled) + percent(v.affectIndividual) + percent(v.gesturePooled) +
             "\n";
  }
  return out;
}

}  // namespace ta::app
