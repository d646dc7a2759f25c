#pragma once
// The study plan's files (docs/planner.md#files): a plan (every cell), a part of one
// (`plan --cells K/N`) and a cached cell, all JSON. Numbers are written with the shortest form
// that reads back as the same double, so a plan merged from parts is the same bytes as one run.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/planner/study_plan.hpp"

namespace ta::io {

inline constexpr int kPlanSchemaVersion = 1;

struct PlanFile {
  PlanOptions options;
  int cellsTotal = 0;
  std::string part;                   // "K/N" for a part, "" for a whole plan
  std::vector<PlanCellResult> cells;  // in cell index order
};

nlohmann::ordered_json planOptionsJson(const PlanOptions& options);
nlohmann::ordered_json planCellJson(const PlanCellResult& cell);
std::string planFileText(const PlanFile& plan);

// Throws InputError naming `source` and the field for anything that is not a plan file.
PlanFile parsePlanFile(const std::string& text, const std::string& source);
PlanCellResult parsePlanCell(const nlohmann::ordered_json& j, const std::string& source);

// The parts of one plan merged into the whole: the same options in every part, every cell once.
// Throws InputError naming the part that differs, a cell given twice, or the first cell missing.
PlanFile mergePlanParts(const std::vector<PlanFile>& parts,
                        const std::vector<std::string>& sources);

// The cache key of a cell: a hash of the options that shape a cell and the cell's knobs (not its
// index, so a cell is reused by any sweep that contains it).
std::string planCellKey(const PlanOptions& options, const PlanCell& cell);

}  // namespace ta::io
