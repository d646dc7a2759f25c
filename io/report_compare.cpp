#include "io/report_compare.hpp"

#include <algorithm>
#include <cmath>

namespace ta::io {
namespace {

using json = nlohmann::ordered_json;

bool skipped(const std::string& key) {
  return key == "timings_seconds" || key == "seconds" || key == "isa";
}

struct Walker {
  double tolerance;
  ReportComparison& out;

  void change(const std::string& path, const std::string& e, const std::string& a, double delta) {
    out.changes.push_back({path, e, a, delta});
    const std::string figure = figureOf(path);
    if (std::find(out.changedFigures.begin(), out.changedFigures.end(), figure) ==
        out.changedFigures.end())
      out.changedFigures.push_back(figure);
  }

  void objects(const json& e, const json& a, const std::string& path) {
    for (auto it = e.begin(); it != e.end(); ++it) {
      if (skipped(it.key())) continue;
      const std::string p = path.empty() ? it.key() : path + "." + it.key();
      if (!a.contains(it.key()))
        change(p, it->dump(), "(absent)", std::nan(""));
      else
        walk(*it, a[it.key()], p);
    }
    // Fields only in the new report are additions (the schema grows, never renames): no change.
  }

  void arrays(const json& e, const json& a, const std::string& path) {
    if (e.size() != a.size()) {
      change(path, std::to_string(e.size()) + " entries", std::to_string(a.size()) + " entries",
             std::nan(""));
      return;
    }
    for (size_t i = 0; i < e.size(); ++i)
      walk(e[i], a[i], path + "[" + std::to_string(i) + "]");
  }

  void walk(const json& e, const json& a, const std::string& path) {
    if (e.is_number() && a.is_number()) {
      ++out.numbersCompared;
      const double d = std::fabs(a.get<double>() - e.get<double>());
      if (!(d <= tolerance)) change(path, e.dump(), a.dump(), d);
    } else if (e.is_object() && a.is_object()) {
      objects(e, a, path);
    } else if (e.is_array() && a.is_array()) {
      arrays(e, a, path);
    } else if (e != a) {
      change(path, e.dump(), a.dump(), std::nan(""));
    }
  }
};

}  // namespace

std::string figureOf(const std::string& path) {
  // The first two levels name a figure where the first is a group of them.
  static const char* kGroups[] = {"affect", "gesture", "grid", "study"};
  const size_t first = path.find_first_of(".[");
  const std::string head = path.substr(0, first);
  if (first == std::string::npos || path[first] != '.' ||
      std::find(std::begin(kGroups), std::end(kGroups), head) == std::end(kGroups))
    return head;
  const size_t second = path.find_first_of(".[", first + 1);
  return path.substr(0, second);
}

ReportComparison compareReports(const json& expected, const json& actual, double tolerance) {
  ReportComparison out;
  Walker{tolerance, out}.walk(expected, actual, "");
  return out;
}

}  // namespace ta::io
