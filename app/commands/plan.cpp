// `touchaffect plan`: the study planner on the digital twin (docs/planner.md). Sweeps
// participants, trials per emotion and sensors; per cell the accuracy with its interval, the
// interval's width and the power to detect a difference. Cells are cached (--cache DIR), split
// into independent parts for a cluster (--cells K/N) and merged (--merge) into the same bytes as
// one run.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "app/cli/command.hpp"
#include "app/cli/common_options.hpp"
#include "app/cli/output_check.hpp"
#include "app/cli/progress_bar.hpp"
#include "app/commands/plan_chart.hpp"
#include "core/error.hpp"
#include "core/progress.hpp"
#include "io/atomic_file.hpp"
#include "io/plan_json.hpp"
#include "io/report_json.hpp"

namespace ta::app {
namespace {

struct PlanArgs {
  PlanOptions plan;
  std::string cells;  // "K/N"
  std::vector<std::string> merge;
  std::string out, cacheDir, png;
  bool json = false, quiet = false;
};

// "K/N" -> (K, N); a usage error otherwise.
std::pair<int, int> parsePart(const std::string& spec) {
  int k = 0, n = 0;
  char slash = 0, rest = 0;
  if (std::sscanf(spec.c_str(), "%d%c%d%c", &k, &slash, &n, &rest) != 3 || slash != '/' || n < 1 ||
      k < 1 || k > n || n > 1000000)
    throw InputError("--cells", "K/N with 1 <= K <= N expected, got '" + spec + "'");
  return {k, n};
}

std::string renderPlanTable(const io::PlanFile& p) {
  std::string out;
  char line[256];
  std::snprintf(line, sizeof line, "%-12s %6s %7s %8s %10s  %-16s %7s  %-16s %7s\n", "participants",
                "scale", "sensors", "trials/e", "accuracy", "95% interval", "width", "fused-direct",
                "power");
  out += line;
  for (const PlanCellResult& r : p.cells) {
    char interval[40], diff[40];
    std::snprintf(interval, sizeof interval, "[%.1f, %.1f]", 100 * r.accuracy.lower,
                  100 * r.accuracy.upper);
    std::snprintf(diff, sizeof diff, "%+.1f [%+.1f, %+.1f]", 100 * r.fusedMinusDirect.estimate,
                  100 * r.fusedMinusDirect.lower, 100 * r.fusedMinusDirect.upper);
    std::snprintf(line, sizeof line, "%-12d %6.2f %7d %8.1f %9.1f%%  %-16s %6.1f  %-16s %6.0f%%\n",
                  r.cell.participants, r.cell.trialScale, r.cell.sensors, r.trialsPerEmotion,
                  100 * r.accuracy.estimate, interval, 100 * r.accuracy.width(), diff,
                  100 * r.power);
    out += line;
  }
  std::snprintf(line, sizeof line,
                "(power: paired test over participants of fused vs direct at alpha %.3g to detect "
                "%+.1f points)\n",
                p.options.alpha, 100 * p.options.difference);
  return out + line;
}

// A cached cell, if the cache has this cell of these options.
bool readCachedCell(const std::string& path, const PlanCell& cell, PlanCellResult& out) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return false;
  const nlohmann::ordered_json j =
      nlohmann::ordered_json::parse(io::readFile(path), nullptr, false);
  if (j.is_discarded()) return false;  // a damaged cache entry is recomputed
  out = io::parsePlanCell(j, path);
  out.cell = cell;  // the same knobs; the index is this sweep's
  return true;
}

io::PlanFile computePlan(const PlanArgs& a) {
  const std::vector<PlanCell> all = planCells(a.plan);
  std::vector<PlanCell> cells = all;
  io::PlanFile file;
  file.options = a.plan;
  file.cellsTotal = int(all.size());
  if (!a.cells.empty()) {
    const auto [k, n] = parsePart(a.cells);
    cells = cellsOfPart(all, k, n);
    file.part = a.cells;
  }
  if (!a.cacheDir.empty()) std::filesystem::create_directories(a.cacheDir);
  Progress progress;
  progress.addTotal(int64_t(cells.size()) * planCellTrees(a.plan));
  ProgressBar bar(progress, "plan", !a.quiet);
  for (const PlanCell& cell : cells) {
    const std::string cached = a.cacheDir.empty()
                                   ? ""
                                   : (std::filesystem::path(a.cacheDir) /
                                      ("cell-" + io::planCellKey(a.plan, cell) + ".json"))
                                         .string();
    PlanCellResult r;
    if (!cached.empty() && readCachedCell(cached, cell, r)) {
      progress.advance(planCellTrees(a.plan));
    } else {
      Progress own;  // analyzeStudy sets its own total
      r = runPlanCell(a.plan, cell, &own);
      progress.advance(planCellTrees(a.plan));
      if (!cached.empty()) io::writeFileAtomically(cached, io::toText(io::planCellJson(r)));
    }
    file.cells.push_back(r);
  }
  return file;
}

io::PlanFile mergeParts(const PlanArgs& a) {
  std::vector<io::PlanFile> parts;
  for (const std::string& path : a.merge)
    parts.push_back(io::parsePlanFile(io::readFile(path, io::kMaxTableBytes, "plan part"), path));
  return io::mergePlanParts(parts, a.merge);
}

void runPlan(const PlanArgs& a) {
  checkOutputFile(a.out, "-o", a.merge);
  checkOutputFile(a.png, "--png", a.merge);
  if (!a.merge.empty() && !a.cells.empty())
    throw InputError("--merge", "merges parts; --cells computes one: give one of them");
  const auto started = std::chrono::steady_clock::now();
  const io::PlanFile plan = a.merge.empty() ? computePlan(a) : mergeParts(a);
  const double seconds = secondsSince(started);
  const std::string text = io::planFileText(plan);
  if (!a.out.empty()) io::writeFileAtomically(a.out, text);
  if (!a.png.empty()) renderPlanChart(plan, a.png);
  if (a.json && a.out.empty())
    std::cout << text;
  else
    std::cout << renderPlanTable(plan);
  if (!a.quiet)
    std::fprintf(stderr, "plan: %zu of %d cells in %.1f s\n", plan.cells.size(), plan.cellsTotal,
                 seconds);
}

CommandRegistration planReg{
    {"plan",
     "Study planner on the digital twin: accuracy with its interval and the power to detect a "
     "difference, over participants, trials per emotion and sensors",
     [](CLI::App& sub) {
       auto a = std::make_shared<PlanArgs>();
       PlanOptions& p = a->plan;
       sub.add_option("--participants", p.participants, "participants per simulated study (list)")
           ->delimiter(',')
           ->transform(integerIn(2, kMaxParticipants))
           ->capture_default_str();
       sub.add_option("--trial-scales", p.trialScales,
                      "trials multiplier of the simulator (list; 1 = the paper's trials)")
           ->delimiter(',')
           ->transform(numberIn(0.05, 100))
           ->capture_default_str();
       sub.add_option("--sensors", p.sensors, "FSRs on the body (list)")
           ->delimiter(',')
           ->transform(integerIn(8, 4096))
           ->capture_default_str();
       addTreesOption(sub, p.trees);
       addFoldsOption(sub, p.folds);
       addSeedOption(sub, p.seed);
       addThreadsOption(sub, p.threads);
       sub.add_option("--difference", p.difference,
                      "difference in accuracy the power is for (fused vs direct; 0.02 = 2 points)")
           ->transform(numberIn(0.0001, 1))
           ->capture_default_str();
       sub.add_option("--alpha", p.alpha, "significance level of that paired test")
           ->transform(numberIn(0.0001, 0.5))
           ->capture_default_str();
       sub.add_option("--bootstrap", p.resamples, "bootstrap resamples of each cell's interval")
           ->transform(integerIn(1, 1000000))
           ->capture_default_str();
       auto* cells = sub.add_option("--cells", a->cells,
                                    "compute only part K of N (cells with index % N == K-1)");
       sub.add_option("--merge", a->merge, "merge these part files into the whole plan")
           ->excludes(cells);
       sub.add_option("-o,--out", a->out, "write the plan (JSON) here");
       sub.add_option("--cache", a->cacheDir, "directory of cached cells (reused when present)");
       sub.add_option("--png", a->png, "render the plan's chart to this PNG (headless)");
       sub.add_flag("--json", a->json, "print the JSON instead of the table (without -o)");
       sub.add_flag("-q,--quiet", a->quiet, "no progress on stderr");
       sub.callback([a] { runPlan(*a); });
     },
     60}};

}  // namespace
}  // namespace ta::app
