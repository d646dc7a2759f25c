#include "io/plan_json.hpp"

#include <cstdio>
#include <map>

#include "core/error.hpp"
#include "io/report_json.hpp"
#include "io/report_significance.hpp"

namespace ta::io {

using json = nlohmann::ordered_json;

namespace {

// The options that shape one cell's result (not the sweep's lists).
json cellShapingOptions(const PlanOptions& o) {
  return {{"trees", o.trees},           {"folds", o.folds}, {"seed", o.seed},
          {"difference", o.difference}, {"alpha", o.alpha}, {"resamples", o.resamples}};
}

// A field of `j`, or an InputError naming it.
const json& field(const json& j, const std::string& key, const std::string& source) {
  if (!j.is_object() || !j.contains(key))
    throw InputError(source, "field '" + key + "' expected in the plan file");
  return j.at(key);
}

double numberField(const json& j, const std::string& key, const std::string& source) {
  const json& v = field(j, key, source);
  if (v.is_null()) return std::numeric_limits<double>::quiet_NaN();
  if (!v.is_number()) throw InputError(source, "field '" + key + "' must be a number");
  return v.get<double>();
}

int intField(const json& j, const std::string& key, const std::string& source) {
  const json& v = field(j, key, source);
  if (!v.is_number_integer()) throw InputError(source, "field '" + key + "' must be an integer");
  return v.get<int>();
}

Interval intervalField(const json& j, const std::string& key, const std::string& source) {
  const json& v = field(j, key, source);
  return {numberField(v, "estimate", source), numberField(v, "lower", source),
          numberField(v, "upper", source)};
}

template <typename T>
std::vector<T> listField(const json& j, const std::string& key, const std::string& source) {
  const json& v = field(j, key, source);
  if (!v.is_array() || v.empty())
    throw InputError(source, "field '" + key + "' must be a non-empty list");
  try {
    return v.get<std::vector<T>>();
  } catch (const json::exception&) {
    throw InputError(source, "field '" + key + "' holds a value of the wrong type");
  }
}

PlanOptions parseOptions(const json& j, const std::string& source) {
  PlanOptions o;
  o.participants = listField<int>(j, "participants", source);
  o.trialScales = listField<double>(j, "trial_scales", source);
  o.sensors = listField<int>(j, "sensors", source);
  o.trees = intField(j, "trees", source);
  o.folds = intField(j, "folds", source);
  const json& seed = field(j, "seed", source);
  if (!seed.is_number_unsigned() && !seed.is_number_integer())
    throw InputError(source, "field 'seed' must be an integer");
  o.seed = seed.get<uint64_t>();
  o.difference = numberField(j, "difference", source);
  o.alpha = numberField(j, "alpha", source);
  o.resamples = intField(j, "resamples", source);
  return o;
}

}  // namespace

json planOptionsJson(const PlanOptions& o) {
  json j = {
      {"participants", o.participants}, {"trial_scales", o.trialScales}, {"sensors", o.sensors}};
  const json shaping = cellShapingOptions(o);
  for (const auto& [key, value] : shaping.items())
    j[key] = value;
  return j;
}

json planCellJson(const PlanCellResult& r) {
  return {{"index", r.cell.index},
          {"participants", r.cell.participants},
          {"trial_scale", r.cell.trialScale},
          {"sensors", r.cell.sensors},
          {"samples", r.samples},
          {"trials_per_emotion", number(r.trialsPerEmotion)},
          {"accuracy", intervalJson(r.accuracy)},
          {"interval_width", number(r.accuracy.width())},
          {"fused_accuracy", intervalJson(r.fusedAccuracy)},
          {"best_alpha", number(r.bestAlpha)},
          {"fused_minus_direct", intervalJson(r.fusedMinusDirect)},
          {"difference_sd", number(r.differenceSd)},
          {"power", number(r.power)}};
}

std::string planFileText(const PlanFile& p) {
  json cells = json::array();
  for (const PlanCellResult& r : p.cells)
    cells.push_back(planCellJson(r));
  const json j = {{"schema", "touchaffect.plan"},
                  {"schema_version", kPlanSchemaVersion},
                  {"options", planOptionsJson(p.options)},
                  {"cells_total", p.cellsTotal},
                  {"part", p.part.empty() ? json(nullptr) : json(p.part)},
                  {"cells", std::move(cells)}};
  return toText(j);
}

PlanCellResult parsePlanCell(const json& j, const std::string& source) {
  PlanCellResult r;
  r.cell.index = intField(j, "index", source);
  r.cell.participants = intField(j, "participants", source);
  r.cell.trialScale = numberField(j, "trial_scale", source);
  r.cell.sensors = intField(j, "sensors", source);
  r.samples = intField(j, "samples", source);
  r.trialsPerEmotion = numberField(j, "trials_per_emotion", source);
  r.accuracy = intervalField(j, "accuracy", source);
  r.fusedAccuracy = intervalField(j, "fused_accuracy", source);
  r.bestAlpha = numberField(j, "best_alpha", source);
  r.fusedMinusDirect = intervalField(j, "fused_minus_direct", source);
  r.differenceSd = numberField(j, "difference_sd", source);
  r.power = numberField(j, "power", source);
  return r;
}

PlanFile parsePlanFile(const std::string& text, const std::string& source) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    // parse_error, or out_of_range when a number overflows a double
    throw InputError(source, std::string("not JSON: ") + e.what());
  }
  if (!j.is_object() || j.value("schema", "") != "touchaffect.plan")
    throw InputError(source, "not a plan file (schema 'touchaffect.plan' expected)");
  if (intField(j, "schema_version", source) != kPlanSchemaVersion)
    throw InputError(source,
                     "plan schema_version " + std::to_string(kPlanSchemaVersion) + " expected");
  PlanFile p;
  p.options = parseOptions(field(j, "options", source), source);
  p.cellsTotal = intField(j, "cells_total", source);
  const json& part = field(j, "part", source);
  p.part = part.is_string() ? part.get<std::string>() : "";
  const json& cells = field(j, "cells", source);
  if (!cells.is_array()) throw InputError(source, "field 'cells' must be a list");
  for (const json& c : cells)
    p.cells.push_back(parsePlanCell(c, source));
  return p;
}

PlanFile mergePlanParts(const std::vector<PlanFile>& parts,
                        const std::vector<std::string>& sources) {
  if (parts.empty()) throw InputError("--merge", "at least one part expected");
  PlanFile out;
  out.options = parts.front().options;
  out.cellsTotal = parts.front().cellsTotal;
  const std::string options = planOptionsJson(out.options).dump();
  std::map<int, PlanCellResult> byIndex;
  for (size_t k = 0; k < parts.size(); ++k) {
    if (planOptionsJson(parts[k].options).dump() != options ||
        parts[k].cellsTotal != out.cellsTotal)
      throw InputError(
          sources[k], "a part of another plan (its options differ from " + sources.front() + "'s)");
    for (const PlanCellResult& c : parts[k].cells) {
      if (c.cell.index < 0 || c.cell.index >= out.cellsTotal)
        throw InputError(sources[k],
                         "cell " + std::to_string(c.cell.index) + " is outside the plan");
      if (!byIndex.emplace(c.cell.index, c).second)
        throw InputError(sources[k], "cell " + std::to_string(c.cell.index) + " is given twice");
    }
  }
  for (int i = 0; i < out.cellsTotal; ++i) {
    const auto it = byIndex.find(i);
    if (it == byIndex.end())
      throw InputError("--merge", "cell " + std::to_string(i) + " of " +
                                      std::to_string(out.cellsTotal) + " is in no part");
    out.cells.push_back(it->second);
  }
  return out;
}

std::string planCellKey(const PlanOptions& o, const PlanCell& c) {
  json j = cellShapingOptions(o);
  j["participants"] = c.participants;
  j["trial_scale"] = c.trialScale;
  j["sensors"] = c.sensors;
  uint64_t h = 1469598103934665603ull;  // FNV-1a 64
  for (unsigned char ch : j.dump()) {
    h ^= ch;
    h *= 1099511628211ull;
  }
  char buffer[17];
  std::snprintf(buffer, sizeof buffer, "%016llx", (unsigned long long)h);
  return buffer;
}

}  // namespace ta::io
