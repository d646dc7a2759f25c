#include "app/gui/plan_panel.hpp"

#include <imgui.h>

#include <chrono>
#include <sstream>

#include "core/error.hpp"
#include "core/progress.hpp"
#include "io/plan_json.hpp"
#include "views/chart.hpp"
#include "views/plan_view.hpp"
#include "views/style.hpp"

namespace ta::app {

PlanPanel::PlanPanel() = default;

PlanPanel::~PlanPanel() {
  cancel();
  join();
}

void PlanPanel::join() {
  if (worker_.joinable()) worker_.join();
}

void PlanPanel::cancel() {
  cancelRequested_ = true;
}

double PlanPanel::fraction() const {
  const int64_t total = treesTotal_.load();
  return total > 0 ? double(treesDone_.load()) / double(total) : 0.0;
}

std::vector<PlanCellResult> PlanPanel::results() const {
  std::lock_guard lock(mutex_);
  return results_;
}

std::string PlanPanel::message() const {
  std::lock_guard lock(mutex_);
  return message_;
}

void PlanPanel::start(const PlanOptions& options) {
  if (running_) return;
  join();
  cancelRequested_ = false;
  running_ = true;
  {
    std::lock_guard lock(mutex_);
    results_.clear();
    message_.clear();
    runOptions_ = options;
  }
  worker_ = std::thread([this, options] { run(options); });
}

// The cells one after another; a cell's progress is mirrored while it runs, and a cancel
// request is forwarded into it.
void PlanPanel::run(PlanOptions options) {
  const auto started = std::chrono::steady_clock::now();
  try {
    const std::vector<PlanCell> cells = planCells(options);
    treesDone_ = 0;
    treesTotal_ = int64_t(cells.size()) * planCellTrees(options);
    for (const PlanCell& cell : cells) {
      const std::string key = io::planCellKey(options, cell);
      PlanCellResult r;
      bool cached = false;
      {
        std::lock_guard lock(mutex_);
        if (auto it = cache_.find(key); it != cache_.end()) {
          r = it->second;
          r.cell = cell;
          cached = true;
        }
      }
      if (!cached) {
        Progress own;
        std::atomic<bool> done{false};
        const int64_t base = treesDone_.load();
        std::thread mirror([&] {
          while (!done) {
            if (cancelRequested_) own.cancelRequested = true;
            treesDone_ = base + std::min(own.done.load(), planCellTrees(options));
            std::this_thread::sleep_for(std::chrono::milliseconds(20));
          }
        });
        try {
          r = runPlanCell(options, cell, &own);
        } catch (...) {
          done = true;
          mirror.join();
          throw;
        }
        done = true;
        mirror.join();
      }
      treesDone_ = int64_t(cell.index + 1) * planCellTrees(options);
      std::lock_guard lock(mutex_);
      cache_[key] = r;
      results_.push_back(r);
    }
    const double s = secondsSince(started);
    std::lock_guard lock(mutex_);
    message_ = "done: " + std::to_string(results_.size()) + " cells in " +
               std::to_string(int(s + 0.5)) + " s";
  } catch (const Cancelled&) {
    std::lock_guard lock(mutex_);
    message_ = "cancelled";
  } catch (const std::exception& e) {
    std::lock_guard lock(mutex_);
    message_ = std::string("failed: ") + e.what();
  }
  running_ = false;
}

namespace {
std::vector<int> parseList(const char* text) {
  std::vector<int> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty()) out.push_back(std::stoi(item));
  return out;
}
}  // namespace

void PlanPanel::draw(float scale) {
  ImGui::TextWrapped(
      "Study planner on the digital twin: accuracy with its 95%% interval, the interval's width "
      "and the power to detect a difference, against the number of participants.");
  ImGui::SetNextItemWidth(220 * scale);
  ImGui::InputText("participants", participants_, sizeof participants_);
  ImGui::SameLine();
  ImGui::SetNextItemWidth(110 * scale);
  ImGui::InputInt("trees", &trees_);
  trees_ = std::clamp(trees_, 1, 100000);
  ImGui::SameLine();
  ImGui::SetNextItemWidth(110 * scale);
  ImGui::SliderFloat("difference", &difference_, 0.005f, 0.1f, "%.3f");
  ImGui::SameLine();
  if (running_) {
    if (ImGui::Button("Cancel")) cancel();
    ImGui::SameLine();
    ImGui::ProgressBar(float(fraction()), ImVec2(160 * scale, 0));
  } else if (ImGui::Button("Run plan")) {
    PlanOptions o;
    try {
      o.participants = parseList(participants_);
      o.trees = trees_;
      o.difference = difference_;
      planCells(o);  // a bad list is a message, not a run
      start(o);
    } catch (const std::exception& e) {
      std::lock_guard lock(mutex_);
      message_ = std::string("participants: ") + e.what();
    }
  }
  const std::string m = message();
  if (!m.empty()) {
    ImGui::SameLine();
    ImGui::PushStyleColor(ImGuiCol_Text, views::toVec4(views::palette::muted));
    ImGui::TextUnformatted(m.c_str());
    ImGui::PopStyleColor();
  }
  const std::vector<PlanCellResult> cells = results();
  if (cells.empty()) return;
  PlanOptions shown;
  {
    std::lock_guard lock(mutex_);
    shown = runOptions_;
  }
  views::drawPlanChart(shown, cells, scale);
}

}  // namespace ta::app
