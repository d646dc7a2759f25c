#include "app/gui/gui.hpp"

#include <imgui.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <future>
#include <iostream>

#include "app/cli/study_source.hpp"
#include "app/gui/figure_export.hpp"
#include "core/error.hpp"
#include "core/evaluation/participant_share.hpp"
#include "core/foreground.hpp"
#include "core/progress.hpp"
#include "views/canvas_imgui.hpp"
#include "views/chart.hpp"
#include "views/figures.hpp"
#include "views/style.hpp"

namespace ta::app {
namespace {

using Clock = std::chrono::steady_clock;
struct ViewInfo {
  const char* name;
  const char* title;
};
const ViewInfo kViews[] = {{"fsr_map", "Live FSR map"},
                           {"confusion", "Confusion grid"},
                           {"losses", "Loss charts"},
                           {"fusion", "Gesture fusion"},
                           {"features", "Features"},
                           {"training", "Training"},
                           {"live", "Live"},
                           {"significance", "Uncertainty"},
                           {"compare", "Compare"}};
constexpr int kAnalysisViews = 5;  // the first five: tabs of their own and the dashboard's panes
constexpr int kFirstRowPanes = 3;  // the dashboard: three panes above, two below

// Pane i of the analysis views laid out in two rows inside `avail`.
ImVec2 paneSize(int i, ImVec2 avail) {
  const float spacing = ImGui::GetStyle().ItemSpacing.x;
  const int inRow = i < kFirstRowPanes ? kFirstRowPanes : kAnalysisViews - kFirstRowPanes;
  return ImVec2((avail.x - spacing * float(inRow - 1)) / float(inRow), (avail.y - spacing) / 2);
}

const char* titleOf(const std::string& name) {
  for (const ViewInfo& v : kViews)
    if (name == v.name) return v.title;
  return name == "dashboard" ? "Dashboard" : "?";
}

// The full-screen windows: no background of their own (the platform clears to WindowBg).
constexpr ImGuiWindowFlags kFixed = ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize |
                                    ImGuiWindowFlags_NoCollapse | ImGuiWindowFlags_NoSavedSettings |
                                    ImGuiWindowFlags_NoBringToFrontOnFocus |
                                    ImGuiWindowFlags_NoBackground;

}  // namespace

const std::vector<std::string>& viewNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const ViewInfo& v : kViews)
      n.push_back(v.name);
    return n;
  }();
  return names;
}

App::App(Platform& platform, std::shared_ptr<const Study> study, std::string studyError,
         const AnalysisOptions& initial)
    : platform_(platform), study_(std::move(study)), studyError_(std::move(studyError)) {
  ui_.options = initial;
  ui_.lossKey = initial.decision.lossKey;
  views::applyStyle(platform_.scale());
  try {
    heatmap_ = std::make_unique<views::HeatmapRenderer>();
  } catch (const std::exception& e) {
    heatmapError_ = e.what();  // the map shows the sensors without shading
    std::cerr << "touchaffect: " << heatmapError_ << "\n";
  }
  commands_.setOnPush([this] { platform_.wake(); });
  adoptStudy();
  lastFrame_ = Clock::now();
}

void App::adoptStudy() {
  if (!study_) return;
  trainer_ = std::make_unique<Trainer>(study_, [this] { platform_.wake(); });
  ui_.playback.trial = 0;
  ui_.playback.time = 0;
  if (!study_->trials.empty()) {  // open on the first trial's moment of peak total pressure
    const Trial& t = study_->trials.front();
    Eigen::Index best = 0;
    if (t.pressure.rows() > 0 && t.pressure.cols() > 0) t.pressure.rowwise().sum().maxCoeff(&best);
    if (t.sampleRate > 0) ui_.playback.time = double(best) / t.sampleRate;
  }
}

void App::loadStudyAsync(std::function<Study()> load, std::string what, bool retrain) {
  loadingWhat_ = std::move(what);
  retrainWhenLoaded_ = retrain;
  loadingSince_ = Clock::now();
  loading_ = std::async(std::launch::async, [this, load = std::move(load)] {
    struct Wake {  // wake the event loop however the load ends
      Platform& p;
      ~Wake() { p.wake(); }
    } wake{platform_};
    return std::make_shared<const Study>(load());
  });
}

void App::pollLoading() {
  using namespace std::chrono_literals;
  if (!loading_.valid() || loading_.wait_for(0s) != std::future_status::ready) return;
  try {
    study_ = loading_.get();
    studyError_.clear();
  } catch (const std::exception& e) {
    study_ = nullptr;
    studyError_ = e.what();
    std::cerr << "touchaffect: " << studyError_ << "\n";
  }
  adoptStudy();
  if (study_ && retrainWhenLoaded_) {
    if (previewTrees_ > 0 && previewTrees_ < ui_.options.forest.trees) {
      AnalysisOptions preview = ui_.options;
      preview.forest.trees = previewTrees_;
      afterPreview_ = ui_.options;
      previewGeneration_ = trainer_->status().generation + 1;
      trainer_->request(preview);
    } else {
      trainer_->request(ui_.options);
    }
  }
}

void App::drawLoading(const views::ViewContext& ctx) {
  const ImVec2 display = ImGui::GetIO().DisplaySize;
  ImGui::SetNextWindowPos(ImVec2(0, 0));
  ImGui::SetNextWindowSize(display);
  ImGui::Begin("TouchAffect", nullptr, kFixed | ImGuiWindowFlags_NoTitleBar);
  const float w = std::min(520 * ctx.scale, display.x * 0.8f);
  ImGui::SetCursorPos(ImVec2((display.x - w) / 2, display.y * 0.38f));
  ImGui::BeginGroup();
  ImGui::PushFont(views::fonts().title);
  ImGui::TextUnformatted("TouchAffect");
  ImGui::PopFont();
  const double t = secondsSince(loadingSince_);
  ImGui::Text("Opening %s...", loadingWhat_.c_str());
  // No progress is reported by the loader: a bar sweeping once a second shows it is alive.
  char overlay[32];
  std::snprintf(overlay, sizeof overlay, "%.1f s", t);
  ImGui::ProgressBar(float(std::fmod(t, 1.0)), ImVec2(w, 0), overlay);
  ImGui::PushStyleColor(ImGuiCol_Text, views::toVec4(views::palette::muted));
  ImGui::TextWrapped(
      "The analysis trains in the background once the study is open; the views "
      "fill in as results arrive.");
  ImGui::PopStyleColor();
  ImGui::EndGroup();
  views::noteMessage("Opening " + loadingWhat_);
  ImGui::End();
}

App::~App() {
  if (loading_.valid()) loading_.wait();  // the loader wakes the platform when done
  commands_.setOnPush({});
  trainer_.reset();  // joins the worker before the platform goes away
  ablation_.reset();
}

void App::ablate(const views::AblateCommand& c) {
  std::shared_ptr<const Analysis> a =
      trainer_ && trainer_->latest() ? trainer_->latest() : injected_;
  if (!a) return;
  if (!ablation_) ablation_ = std::make_unique<AblationRunner>([this] { platform_.wake(); });
  try {
    ablation_->request(a, c.key, c.gestures ? AblationTarget::Gestures : AblationTarget::Affect);
  } catch (const std::exception& e) {
    notice_ = e.what();
  }
}

void App::applyCommands() {
  for (views::Command& command : commands_.drain()) {
    std::visit(
        [&](auto&& c) {
          using T = std::decay_t<decltype(c)>;
          if constexpr (std::is_same_v<T, views::RetrainCommand>) {
            afterPreview_.reset();  // the user's request replaces the staged one
            ui_.options = c.options;
            if (trainer_) trainer_->request(c.options);
          } else if constexpr (std::is_same_v<T, views::CancelTrainingCommand>) {
            afterPreview_.reset();
            if (trainer_) trainer_->cancel();
          } else if constexpr (std::is_same_v<T, views::SetAlphaCommand>) {
            ui_.alpha = std::clamp(c.alpha, 0.0, 1.0);
          } else if constexpr (std::is_same_v<T, views::SelectTrialCommand>) {
            if (study_ && c.trial >= 0 && c.trial < int(study_->trials.size())) {
              ui_.playback.trial = c.trial;
              ui_.playback.time = 0;
            }
          } else if constexpr (std::is_same_v<T, views::SetTimeCommand>) {
            ui_.playback.time = std::max(0.0, c.seconds);
          } else if constexpr (std::is_same_v<T, views::SetPlayingCommand>) {
            ui_.playback.playing = c.playing;
          } else if constexpr (std::is_same_v<T, views::SetSpeedCommand>) {
            ui_.playback.speed = std::clamp(c.speed, 0.05f, 16.0f);
          } else if constexpr (std::is_same_v<T, views::QuitCommand>) {
            quit_ = true;
          } else if constexpr (std::is_same_v<T, views::SelectTabCommand>) {
            selectTab_ = c.tab;
          } else if constexpr (std::is_same_v<T, views::SelectLossCommand>) {
            ui_.lossKey = c.key;
          } else if constexpr (std::is_same_v<T, views::SetParticipantCommand>) {
            ui_.participant = c.participant;
          } else if constexpr (std::is_same_v<T, views::SaveFiguresCommand>) {
            saveFigures();
          } else if constexpr (std::is_same_v<T, views::AblateCommand>) {
            ablate(c);
          } else if constexpr (std::is_same_v<T, views::CancelAblationCommand>) {
            if (ablation_) ablation_->cancel();
          } else if constexpr (std::is_same_v<T, views::ShowTrialsCommand>) {
            showTrials(c);
          }
        },
        command);
  }
}

void App::setAnalysis(std::shared_ptr<const Analysis> analysis) {
  injected_ = std::move(analysis);
}

void App::setLive(std::shared_ptr<const views::LiveSnapshot> snapshot,
                  std::shared_ptr<const EarlyRecognitionResult> early) {
  injectedLive_ = std::move(snapshot);
  injectedEarly_ = std::move(early);
}

bool App::frame(const std::string& only) {
  views::clearMessagesShown();
  pollLoading();
  applyCommands();
  if (quit_) return false;
  if (afterPreview_ && trainer_ && !trainer_->busy()) {
    // The preview is on screen (or failed): start the requested analysis.
    if (trainer_->latest()) trainer_->request(*afterPreview_);
    afterPreview_.reset();
  }
  const double dt = ImGui::GetIO().DeltaTime;
  if (ui_.playback.playing && study_ && !study_->trials.empty()) {
    const Trial& t =
        study_->trials[std::clamp(ui_.playback.trial, 0, int(study_->trials.size()) - 1)];
    ui_.playback.time += dt * ui_.playback.speed;
    if (ui_.playback.time > t.duration()) ui_.playback.time = 0;  // loop the trial
  }
  views::ViewContext ctx;
  ctx.study = study_;
  ctx.studyError = studyError_;
  ctx.analysis = injected_;
  if (trainer_) {
    ctx.training = trainer_->status();
    if (auto latest = trainer_->latest()) ctx.analysis = latest;
  }
  if (ablation_) ctx.ablation = ablation_->status();
  if (!ctx.analysis && !injectedError_.empty() && !ctx.training.running &&
      ctx.training.message.empty()) {
    ctx.training.failed = true;
    ctx.training.message = injectedError_;
  }
  ctx.ui = &ui_;
  ctx.commands = &commands_;
  ctx.heatmap = heatmap_.get();
  ctx.scale = platform_.scale();
  ctx.screenshot = platform_.headless() && !pointerInput_;
  ctx.preview = ctx.analysis && previewGeneration_ > 0 &&
                ctx.training.generation == previewGeneration_ &&
                ctx.analysis->options.forest.trees < ui_.options.forest.trees;
  ctx.stale = training_.stale();

  if (loading_.valid())
    drawLoading(ctx);
  else if (only.empty())
    drawInteractive(ctx);
  else if (only == "dashboard")
    drawDashboard(ctx);
  else
    drawSingle(ctx, only);
  return !quit_;
}

void App::drawView(const views::ViewContext& ctx, const std::string& name) {
  if (name == "fsr_map")
    fsrMap_.draw(ctx);
  else if (name == "confusion")
    confusion_.draw(viewContext(ctx, name));
  else if (name == "losses")
    losses_.draw(viewContext(ctx, name));
  else if (name == "fusion")
    fusion_.draw(viewContext(ctx, name));
  else if (name == "features")
    features_.draw(ctx);
  else if (name == "training")
    training_.draw(ctx);
  else if (name == "compare")
    compare_.draw(study_, ctx.analysis, ui_.options, ctx.scale);
  else if (name == "significance") {
    versus_.draw(ctx);
    significance_.draw(ctx);
  } else if (name == "live") {
    if (injectedLive_)
      liveView_.draw(injectedLive_.get(), injectedEarly_.get(), ctx.scale);
    else
      live_.draw(study_, ctx.scale);
  }
}

void App::showTrials(const views::ShowTrialsCommand& c) {
  ui_.trialSet.clear();
  for (int t : c.trials)
    if (study_ && t >= 0 && t < int(study_->trials.size())) ui_.trialSet.push_back(t);
  std::sort(ui_.trialSet.begin(), ui_.trialSet.end());
  ui_.trialSet.erase(std::unique(ui_.trialSet.begin(), ui_.trialSet.end()), ui_.trialSet.end());
  ui_.trialSetName = ui_.trialSet.empty() ? "" : c.name;
  if (ui_.trialSet.empty()) return;
  ui_.playback.trial = ui_.trialSet.front();
  ui_.playback.time = 0;
  selectTab_ = "fsr_map";
}

views::ViewContext App::viewContext(const views::ViewContext& ctx, const std::string& view) {
  // The views that draw out-of-fold decisions per sample, which a participant's share restricts;
  // the others show every participant (the Features view lists them side by side).
  const bool perSample = view == "confusion" || view == "losses" || view == "fusion";
  return perSample ? participantContext(ctx) : ctx;
}

views::ViewContext App::figureContext(const views::ViewContext& ctx, const std::string& figure) {
  const views::FigureSpec* spec = views::findFigure(figure);
  return spec ? viewContext(ctx, spec->view) : ctx;  // an unknown figure: figureUnavailable says so
}

views::ViewContext App::participantContext(const views::ViewContext& ctx) {
  const int p = ui_.participant;
  if (!ctx.analysis || !study_ || p < 0 || p >= int(study_->participants.size())) return ctx;
  if (shareOf_ != ctx.analysis || shareParticipant_ != p) {
    shareOf_ = ctx.analysis;
    shareParticipant_ = p;
    try {
      share_ = std::make_shared<const Analysis>(
          participantShare(*ctx.analysis, p, study_->participants[size_t(p)]));
    } catch (const std::out_of_range&) {
      share_.reset();  // no samples of theirs in these results (a subset without them)
    }
  }
  if (!share_) return ctx;
  views::ViewContext shown = ctx;
  shown.analysis = share_;
  shown.participantShown = study_->participants[size_t(p)];
  return shown;
}

std::string App::statusLine(const views::ViewContext& ctx) const {
  const views::TrainingStatus& st = ctx.training;
  char buf[256];
  std::string shown;
  if (ctx.analysis) {
    std::snprintf(buf, sizeof buf, "%s  -  %s%d trees, %d-fold CV%s",
                  ctx.analysis->studyName.c_str(), ctx.preview ? "preview: " : "",
                  ctx.analysis->options.forest.trees, ctx.analysis->options.folds,
                  ctx.stale ? " (stale: settings changed, Retrain)" : "");
    shown = buf;
  }
  if (st.running) {
    std::snprintf(buf, sizeof buf, "Training %.0f%%, stage %d/%d: %s", 100 * st.fraction,
                  st.stageIndex, st.stageCount, st.stage.empty() ? "starting" : st.stage.c_str());
    return shown.empty() ? buf : std::string(buf) + "   |   on screen: " + shown;
  }
  if (st.cancelled)
    return "Training cancelled" + (shown.empty() ? "" : "   |   on screen: " + shown);
  if (!shown.empty()) return shown;
  return ctx.study ? "no results yet" : "no study";
}

FigureFiles App::figureFiles(const std::string& figure,
                             const std::shared_ptr<const Analysis>& analysis, float scale,
                             bool svg) {
  views::ViewContext everyone;
  everyone.analysis = analysis;
  const views::ViewContext shown = figureContext(everyone, figure);
  const std::string& participant = shown.participantShown;
  return {figureStem(figure, participant),
          svg ? views::figureSvg(figure, *shown.analysis, scale, views::screenFontMetrics(),
                                 participant)
              : std::string(),
          views::figureCsv(figure, *shown.analysis)};
}

void App::saveFigures() {
  const std::shared_ptr<const Analysis> a =
      trainer_ && trainer_->latest() ? trainer_->latest() : injected_;
  if (!a) return;
  try {
    std::filesystem::create_directories(figuresDir_);
    int written = 0;
    for (const std::string& frame : figureFrames({}, a.get())) {
      writeFigureFiles(figuresDir_, figureFiles(figureOfFrame(frame), a, ui_.figureScale, true));
      ++written;
    }
    // A participant's share is saved beside everyone's figures (NAME_P07), never over them.
    views::ViewContext everyone;
    everyone.analysis = a;
    const std::string participant = participantContext(everyone).participantShown;
    notice_ =
        std::to_string(written) + " figures (SVG + CSV) in " + figuresDir_ +
        (participant.empty() ? ""
                             : "; the confusion, loss and fusion ones of " + participant + " only");
  } catch (const std::exception& e) {
    notice_ = std::string("Saving the figures failed: ") + e.what();
  }
}

// One line: what is on screen and what runs (clipped where the window is narrow), then the
// Save figures, Open and Keys buttons and the frame time at the right.
void App::drawStatusBar(const views::ViewContext& ctx) {
  char frameText[64];
  // The time a frame takes to draw (not ImGui's frame rate: an idle window sleeps between
  // events, which would read as a low rate).
  if (const double ms = pacer_.recentMeanMs(30); ms > 0)
    std::snprintf(frameText, sizeof frameText, "frame %.1f ms", ms);
  else
    std::snprintf(frameText, sizeof frameText, "TouchAffect %s", TOUCHAFFECT_VERSION);
  const ImGuiStyle& style = ImGui::GetStyle();
  auto buttonWidth = [&](const char* label) {
    return ImGui::CalcTextSize(label).x + 2 * style.FramePadding.x + style.ItemSpacing.x;
  };
  const char* kFigures = "Save figures";
  const char* kOpen = "Open study (Ctrl+O)";
  const char* kKeys = "Keys (F1)";
  const bool figures = ctx.analysis && !ctx.screenshot;
  const float right = (figures ? buttonWidth(kFigures) : 0) + buttonWidth(kOpen) +
                      buttonWidth(kKeys) + ImGui::CalcTextSize(frameText).x + 8 * ctx.scale;
  const ImVec2 p = ImGui::GetCursorScreenPos();
  const float leftWidth = std::max(0.0f, ImGui::GetContentRegionAvail().x - right);
  std::string left = statusLine(ctx);
  if (!notice_.empty()) left += "   |   " + notice_;
  ImGui::PushClipRect(p, ImVec2(p.x + leftWidth, p.y + ImGui::GetFrameHeight()), true);
  ImGui::PushStyleColor(ImGuiCol_Text, views::toVec4(views::palette::muted));
  ImGui::TextUnformatted(left.c_str());
  ImGui::PopStyleColor();
  ImGui::PopClipRect();
  if (ImGui::IsItemHovered() && ImGui::CalcTextSize(left.c_str()).x > leftWidth)
    ImGui::SetTooltip("%s", left.c_str());
  ImGui::SameLine(ImGui::GetWindowContentRegionMax().x - right);
  if (figures) {
    if (ImGui::SmallButton(kFigures)) commands_.push(views::SaveFiguresCommand{});
    if (ImGui::IsItemHovered())
      ImGui::SetTooltip("Every chart as a figure at column width: SVG and CSV into %s/",
                        figuresDir_.c_str());
    ImGui::SameLine();
  }
  if (ImGui::SmallButton(kOpen)) openDialog_ = true;
  ImGui::SameLine();
  if (ImGui::SmallButton(kKeys)) helpOpen_ = !helpOpen_;
  ImGui::SameLine();
  ImGui::TextDisabled("%s", frameText);
}

void App::drawInteractive(const views::ViewContext& ctx) {
  const ImVec2 display = ImGui::GetIO().DisplaySize;
  ImGui::SetNextWindowPos(ImVec2(0, 0));
  ImGui::SetNextWindowSize(display);
  ImGui::Begin("TouchAffect", nullptr, kFixed | ImGuiWindowFlags_NoTitleBar);
  hoveredView_ = {};
  const float status = ImGui::GetFrameHeightWithSpacing();
  const float sidebar = std::min(340 * ctx.scale, display.x * 0.3f);
  const float h = ImGui::GetContentRegionAvail().y - status;
  ImGui::BeginChild("sidebar", ImVec2(sidebar, h), true);
  noteViewWindow("training");
  drawView(ctx, "training");
  ImGui::EndChild();
  ImGui::SameLine();
  ImGui::BeginChild("main", ImVec2(0, h), false);
  if (ImGui::BeginTabBar("views")) {
    // A SelectTabCommand opens its tab once (ImGui then keeps the user's choice).
    auto flags = [&](const char* name) {
      return selectTab_ == name ? ImGuiTabItemFlags_SetSelected : ImGuiTabItemFlags_None;
    };
    for (int i = 0; i < kAnalysisViews; ++i) {
      if (ImGui::BeginTabItem(kViews[i].title, nullptr, flags(kViews[i].name))) {
        currentTab_ = kViews[i].name;
        ImGui::BeginChild(kViews[i].name, ImVec2(0, 0), true);
        noteViewWindow(kViews[i].name);
        drawView(ctx, kViews[i].name);
        ImGui::EndChild();
        ImGui::EndTabItem();
      }
    }
    if (ImGui::BeginTabItem("All views", nullptr, flags("all"))) {
      currentTab_ = "all";
      const ImVec2 avail = ImGui::GetContentRegionAvail();
      for (int i = 0; i < kAnalysisViews; ++i) {
        const ImVec2 size = paneSize(i, avail);
        if (i != 0 && i != kFirstRowPanes) ImGui::SameLine();
        ImGui::BeginChild(kViews[i].name, size, true);
        noteViewWindow(kViews[i].name);
        drawView(ctx, kViews[i].name);
        ImGui::EndChild();
      }
      ImGui::EndTabItem();
    }
    if (ImGui::BeginTabItem("Uncertainty", nullptr, flags("significance"))) {
      ImGui::BeginChild("significance", ImVec2(0, 0), true);
      drawView(ctx, "significance");
      ImGui::EndChild();
      ImGui::EndTabItem();
    }
    if (ImGui::BeginTabItem("Compare", nullptr, flags("compare"))) {
      currentTab_ = "compare";
      ImGui::BeginChild("compare", ImVec2(0, 0), true);
      noteViewWindow("compare");
      drawView(ctx, "compare");
      ImGui::EndChild();
      ImGui::EndTabItem();
    }
    if (ImGui::BeginTabItem("Plan", nullptr, flags("plan"))) {
      ImGui::BeginChild("plan", ImVec2(0, 0), true);
      plan_.draw(ctx.scale);
      ImGui::EndChild();
      ImGui::EndTabItem();
    }
    // Live mode (docs/live.md): stream frames in, recognise while the touch happens.
    if (ImGui::BeginTabItem("Live", nullptr, flags("live"))) {
      currentTab_ = "live";
      ImGui::BeginChild("live", ImVec2(0, 0), true);
      noteViewWindow("live");
      drawView(ctx, "live");
      ImGui::EndChild();
      ImGui::EndTabItem();
    }
    // Record mode (docs/recording.md): run a protocol with a participant.
    if (ImGui::BeginTabItem("Record", nullptr, flags("record"))) {
      ImGui::BeginChild("record", ImVec2(0, 0), true);
      record_.draw(ctx.scale);
      ImGui::EndChild();
      ImGui::EndTabItem();
    }
    ImGui::EndTabBar();
    selectTab_.clear();
  }
  ImGui::EndChild();
  drawStatusBar(ctx);
  ImGui::End();
  drawOverlays(ctx);
}

void App::drawDashboard(const views::ViewContext& ctx) {
  const ImVec2 display = ImGui::GetIO().DisplaySize;
  ImGui::SetNextWindowPos(ImVec2(0, 0));
  ImGui::SetNextWindowSize(display);
  ImGui::Begin("TouchAffect dashboard", nullptr, kFixed | ImGuiWindowFlags_NoTitleBar);
  const float sidebar = std::min(300 * ctx.scale, display.x * 0.25f);
  const ImVec2 avail = ImGui::GetContentRegionAvail();
  ImGui::BeginChild("training", ImVec2(sidebar, avail.y), true);
  drawView(ctx, "training");
  ImGui::EndChild();
  ImGui::SameLine();
  ImGui::BeginGroup();
  const ImVec2 rest(ImGui::GetContentRegionAvail().x, avail.y);
  for (int i = 0; i < kAnalysisViews; ++i) {
    if (i != 0 && i != kFirstRowPanes) ImGui::SameLine();
    ImGui::BeginChild(kViews[i].name, paneSize(i, rest), true, ImGuiWindowFlags_MenuBar);
    if (ImGui::BeginMenuBar()) {
      ImGui::PushFont(views::fonts().bold);
      ImGui::TextUnformatted(kViews[i].title);
      ImGui::PopFont();
      ImGui::EndMenuBar();
    }
    drawView(ctx, kViews[i].name);
    ImGui::EndChild();
  }
  ImGui::EndGroup();
  ImGui::End();
}

void App::drawSingle(const views::ViewContext& ctx, const std::string& name) {
  const ImVec2 display = ImGui::GetIO().DisplaySize;
  if (isFigureFrame(name)) {
    drawFigureFrame(ctx, figureOfFrame(name));
    return;
  }
  ImGui::SetNextWindowPos(ImVec2(0, 0));
  ImGui::SetNextWindowSize(display);
  // (PushFont around Begin would unbalance the draw lists' texture stacks: heading inside.)
  ImGui::Begin(titleOf(name), nullptr, kFixed | ImGuiWindowFlags_NoTitleBar);
  ImGui::PushFont(views::fonts().title);
  ImGui::TextUnformatted(titleOf(name));
  ImGui::PopFont();
  ImGui::SameLine();
  ImGui::PushStyleColor(ImGuiCol_Text, views::toVec4(views::palette::muted));
  ImGui::TextUnformatted(ctx.study ? ctx.study->name.c_str() : "");
  ImGui::PopStyleColor();
  ImGui::Separator();
  drawView(ctx, name);
  ImGui::End();
}

Activity App::activity() const {
  if (loading_.valid()) return Activity::Loading;
  if (ui_.playback.playing || live_.streaming()) return Activity::Playing;
  if (record_.running()) return Activity::Recording;  // the Record tab's live map
  if ((trainer_ && trainer_->busy()) || live_.busy() || (ablation_ && ablation_->busy()) ||
      versus_.running())
    return Activity::Training;
  return Activity::Idle;
}

void App::requestStop() {
  stopRequested_ = true;
  platform_.wake();
}

void App::drawFigureFrame(const views::ViewContext& ctx, const std::string& figure) {
  ImGui::SetNextWindowPos(ImVec2(0, 0));
  ImGui::SetNextWindowSize(ImGui::GetIO().DisplaySize);
  ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, ImVec2(0, 0));
  ImGui::Begin("figure", nullptr, kFixed | ImGuiWindowFlags_NoTitleBar);
  ImGui::PopStyleVar();
  const views::ViewContext shown = figureContext(ctx, figure);
  if (shown.analysis && views::figureUnavailable(figure, *shown.analysis).empty()) {
    // The foreground list: no window clips it, so the figure's edges are drawn as the SVG's are.
    views::DrawListCanvas canvas(ImGui::GetForegroundDrawList());
    views::drawFigure(canvas, ImVec2(0, 0), figure, *shown.analysis, shown.scale,
                      shown.participantShown);
  }
  ImGui::End();
}

void App::runLoop() {
  lastFrame_ = Clock::now();
  pacer_ = FramePacer();
  while (!stopRequested_ && !(stopFlag_ && *stopFlag_)) {
    const double wait = pacer_.beforeFrame(activity());
    const auto waitStart = Clock::now();
    if (!platform_.beginFrame(wait)) break;
    pacer_.afterWait(secondsSince(waitStart), wait);
    const auto start = Clock::now();
    const Activity doing = activity();
    bool keep = false;
    {
      // The frame has the cores to itself: training parks between trees until it is shown.
      const ForegroundTurn turn;
      keep = frame();
      platform_.endFrame();
    }
    pacer_.record(doing, 1000 * secondsSince(start));
    saveFigureIfRequested();
    if (!keep) break;
  }
}

App::FrameStats App::frameStats() const {
  FrameStats s;
  const FramePacer::Stats all = pacer_.stats(), training = pacer_.stats(Activity::Training);
  s.frames = all.frames;
  s.meanMs = all.meanMs;
  s.maxMs = all.maxMs;
  s.p95Ms = all.p95Ms;
  s.framesWhileTraining = training.frames;
  s.meanMsWhileTraining = training.meanMs;
  s.p95MsWhileTraining = training.p95Ms;
  return s;
}

}  // namespace ta::app
