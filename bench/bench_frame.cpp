// Frame time of the app at 1280x800, headless on Mesa llvmpipe (EGL); the target is <= 16 ms a
// frame while a forest trains. One app on the simulated default study renders every tab of the
// interactive layout (and the dashboard) with the background trainer idle, then the same while
// the trainer runs the default analysis (500 trees, 10-fold, pooled + individual + gestures).
// A frame = beginFrame + App::frame + endFrame + glFinish (the rasteriser's work included).
// Counters: mean_ms, p95_ms, max_ms (wall) over the frames of each benchmark; training_frac = the
// share of those frames during which the trainer was busy (should be 1 in the training group);
// ui_cpu_ms and raster_cpu_ms = CPU per frame of the UI thread and of Mesa's llvmpipe rasteriser
// threads (from /proc/self/task, 10 ms ticks summed over the run): what a frame costs whatever
// else the machine runs, so a shared, loaded machine's wall times can be read against them.
// "fsr_map_paused" is the FSR map tab with playback stopped (no heat-map pass): against
// "fsr_map" it shows what the heat map costs a playing frame. BM_Heatmap/{coarse,per_pixel_half}
// time the heat map alone (see heatmapBench).
//   build/bench_frame [--benchmark_filter=...]   (TOUCHAFFECT_BENCH_FRAMES=N frames per case)
#include <GL/gl.h>
#include <backends/imgui_impl_opengl3.h>
#include <benchmark/benchmark.h>
#include <dirent.h>
#include <imgui.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <numeric>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "app/cli/study_source.hpp"
#include "app/gui/gui.hpp"
#include "core/foreground.hpp"
#include "views/heatmap.hpp"

namespace {

using Clock = std::chrono::steady_clock;
using namespace ta;

struct Session {
  std::unique_ptr<app::Platform> platform;
  std::unique_ptr<app::App> app;
  std::shared_ptr<const Study> study;
  AnalysisOptions full;  // the default analysis, trained while the "training" group runs
  uint64_t seed = 1;
};
Session* session = nullptr;

int framesPerCase() {
  const char* v = std::getenv("TOUCHAFFECT_BENCH_FRAMES");
  return v ? std::max(10, std::atoi(v)) : 120;
}

// CPU seconds so far of the UI (main) thread and of the llvmpipe threads.
struct ThreadCpu {
  double ui = 0, raster = 0;
};
ThreadCpu threadCpu() {
  ThreadCpu t;
  const double tick = 1.0 / double(sysconf(_SC_CLK_TCK));
  const std::string self = std::to_string(getpid());
  DIR* dir = opendir("/proc/self/task");
  if (!dir) return t;
  while (dirent* e = readdir(dir)) {
    if (e->d_name[0] == '.') continue;
    std::ifstream in(std::string("/proc/self/task/") + e->d_name + "/stat");
    std::string line;
    std::getline(in, line);
    const size_t open = line.find('('), close = line.rfind(')');
    if (open == std::string::npos || close == std::string::npos) continue;
    const std::string comm = line.substr(open + 1, close - open - 1);
    std::istringstream rest(line.substr(close + 2));
    std::string field;
    double utime = 0, stime = 0;
    for (int i = 3; i <= 15 && rest >> field; ++i) {  // fields 14, 15: utime, stime (ticks)
      if (i == 14) utime = std::stod(field);
      if (i == 15) stime = std::stod(field);
    }
    const double seconds = (utime + stime) * tick;
    if (self == e->d_name)
      t.ui += seconds;
    else if (comm.rfind("llvmpipe", 0) == 0)
      t.raster += seconds;
  }
  closedir(dir);
  return t;
}

// Keeps the trainer busy: a new request (next seed) whenever it finished.
void keepTraining() {
  if (!session->app->trainer()->busy()) {
    AnalysisOptions o = session->full;
    o.forest.seed = ++session->seed;
    session->app->commands().push(views::RetrainCommand{o});
  }
}

// Where a frame's wall time goes: building it (App::frame: the views' ImGui calls), submitting it
// (ImGui::Render and the GL calls of ImGui's OpenGL backend) and waiting for llvmpipe to
// rasterise it (glFinish); and what the last frame drew: vertices and draw calls in all, and the
// window (view) with the most vertices, printed to stderr.
struct FrameParts {
  double build = 0, submit = 0, raster = 0;
  int frames = 0;
  void add(Clock::time_point t0, Clock::time_point t1, Clock::time_point t2, Clock::time_point t3) {
    build += std::chrono::duration<double, std::milli>(t1 - t0).count();
    submit += std::chrono::duration<double, std::milli>(t2 - t1).count();
    raster += std::chrono::duration<double, std::milli>(t3 - t2).count();
    ++frames;
  }
  void report(benchmark::State& state, const std::string& tab) const {
    if (!frames) return;
    state.counters["build_ms"] = build / frames;
    state.counters["submit_ms"] = submit / frames;
    state.counters["raster_wait_ms"] = raster / frames;
    const ImDrawData* d = ImGui::GetDrawData();
    if (!d) return;
    state.counters["vertices"] = d->TotalVtxCount;
    int calls = 0;
    std::vector<std::pair<int, std::string>> lists;
    for (int i = 0; i < d->CmdListsCount; ++i) {
      const ImDrawList* l = d->CmdLists[i];
      calls += l->CmdBuffer.Size;
      lists.emplace_back(l->VtxBuffer.Size, l->_OwnerName ? l->_OwnerName : "?");
    }
    state.counters["draw_calls"] = calls;
    std::sort(lists.rbegin(), lists.rend());
    std::string top;
    for (size_t i = 0; i < lists.size() && i < 3; ++i)
      top += (i ? ", " : "") + lists[i].second + " " + std::to_string(lists[i].first);
    std::fprintf(stderr, "bench_frame: %s: most vertices: %s\n", tab.c_str(), top.c_str());
  }
};

// Renders `data` again (+ glFinish) and returns the best of 5 wall times in ms.
double rasterMs(ImDrawData& data) {
  double best = 1e9;
  for (int r = 0; r < 5; ++r) {
    glFinish();
    const auto t0 = Clock::now();
    ImGui_ImplOpenGL3_RenderDrawData(&data);
    glFinish();
    best = std::min(best, std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  }
  return best;
}

// The draw calls of one draw list rendered one at a time (the others' element counts set to 0
// meanwhile): the costliest three, with their triangles, texture and clip rectangle.
void profileDrawCalls(const std::string& tab, ImDrawData one) {
  ImDrawList* l = one.CmdLists[0];
  std::vector<unsigned> counts;
  for (const ImDrawCmd& c : l->CmdBuffer)
    counts.push_back(c.ElemCount);
  std::vector<std::pair<double, std::string>> cost;
  for (int j = 0; j < l->CmdBuffer.Size; ++j) {
    for (int k = 0; k < l->CmdBuffer.Size; ++k)
      l->CmdBuffer[k].ElemCount = k == j ? counts[size_t(k)] : 0;
    const ImDrawCmd& c = l->CmdBuffer[j];
    ImVec2 lo(1e9f, 1e9f), hi(-1e9f, -1e9f);  // where the call's vertices are
    for (unsigned e = 0; e < counts[size_t(j)]; ++e) {
      const ImVec2 v = l->VtxBuffer[int(c.VtxOffset + l->IdxBuffer[int(c.IdxOffset + e)])].pos;
      lo = ImVec2(std::min(lo.x, v.x), std::min(lo.y, v.y));
      hi = ImVec2(std::max(hi.x, v.x), std::max(hi.y, v.y));
    }
    char what[200];
    std::snprintf(what, sizeof what,
                  "call %d: %u triangles, texture %s, vertices in (%.0f,%.0f)-(%.0f,%.0f)", j,
                  counts[size_t(j)] / 3,
                  c.TextureId == ImGui::GetIO().Fonts->TexID ? "font atlas" : "other", lo.x, lo.y,
                  hi.x, hi.y);
    cost.emplace_back(rasterMs(one), what);
  }
  for (int k = 0; k < l->CmdBuffer.Size; ++k)
    l->CmdBuffer[k].ElemCount = counts[size_t(k)];
  std::sort(cost.rbegin(), cost.rend());
  for (size_t i = 0; i < cost.size() && i < 5; ++i)
    std::fprintf(stderr, "bench_frame: %s:   raster %.2f ms  %s\n", tab.c_str(), cost[i].first,
                 cost[i].second.c_str());
}

// With TOUCHAFFECT_BENCH_PROFILE set: the last frame's draw lists rendered again one at a time
// (each + glFinish, the best of 5), so the rasteriser's time is split by window (view) and
// printed to stderr, the costliest first, and the costliest list by draw call.
void profileDrawLists(const std::string& tab) {
  if (!std::getenv("TOUCHAFFECT_BENCH_PROFILE")) return;
  ImDrawData* all = ImGui::GetDrawData();
  if (!all || !all->Valid) return;
  std::vector<std::pair<double, std::string>> cost;
  for (int i = 0; i < all->CmdListsCount; ++i) {
    ImDrawData one = *all;
    one.CmdLists = &all->CmdLists[i];
    one.CmdListsCount = 1;
    one.TotalVtxCount = all->CmdLists[i]->VtxBuffer.Size;
    one.TotalIdxCount = all->CmdLists[i]->IdxBuffer.Size;
    const double best = rasterMs(one);
    const ImDrawList* l = all->CmdLists[i];
    cost.emplace_back(best, std::string(l->_OwnerName ? l->_OwnerName : "?") + " (" +
                                std::to_string(l->CmdBuffer.Size) + " calls, " +
                                std::to_string(l->VtxBuffer.Size) + " vertices)");
  }
  std::sort(cost.rbegin(), cost.rend());
  for (const auto& [ms, what] : cost)
    std::fprintf(stderr, "bench_frame: %s: raster %.2f ms  %s\n", tab.c_str(), ms, what.c_str());
  int costliest = 0;  // the list named first above
  for (int i = 0; i < all->CmdListsCount; ++i)
    if (!cost.empty() &&
        cost.front().second.rfind(all->CmdLists[i]->_OwnerName ? all->CmdLists[i]->_OwnerName : "?",
                                  0) == 0)
      costliest = i;
  ImDrawData one = *all;
  one.CmdLists = &all->CmdLists[costliest];
  one.CmdListsCount = 1;
  profileDrawCalls(tab, one);
}

void frameBench(benchmark::State& state, std::string tab, bool training) {
  app::App& a = *session->app;
  app::Platform& p = *session->platform;
  if (training) {
    keepTraining();
  } else {
    a.commands().push(views::CancelTrainingCommand{});
    a.trainer()->waitIdle(std::chrono::seconds(120));
  }
  const bool dashboard = tab == "dashboard";
  // "empty": one full-screen window with a line of text, no views: llvmpipe's floor per frame.
  const bool empty = tab == "empty";
  auto draw = [&] {
    if (!empty) return void(a.frame(dashboard ? "dashboard" : ""));
    ImGui::SetNextWindowPos(ImVec2(0, 0));
    ImGui::SetNextWindowSize(ImGui::GetIO().DisplaySize);
    ImGui::Begin("empty", nullptr, ImGuiWindowFlags_NoDecoration);
    ImGui::TextUnformatted("empty frame");
    ImGui::End();
  };
  // "fsr_map_paused": the same tab with playback stopped, so the heat map is not re-rendered;
  // the difference to "fsr_map" is what the heat-map passes cost.
  const bool paused = tab == "fsr_map_paused";
  if (!dashboard && !empty) a.commands().push(views::SelectTabCommand{paused ? "fsr_map" : tab});
  // Playback on the FSR map: the heat map changes every frame (its worst case).
  a.commands().push(views::SetPlayingCommand{tab == "fsr_map" || tab == "all"});
  // Settle: the tab switch, first-use allocations and llvmpipe's JIT of new shader variants
  // (hundreds of ms once, not a per-frame cost).
  for (int i = 0; i < 30; ++i) {
    p.beginFrame(0);
    draw();
    p.endFrame();
    p.finish();
  }
  std::vector<double> ms;
  FrameParts parts;
  int busy = 0;
  const ThreadCpu cpu0 = threadCpu();
  for (auto _ : state) {
    if (training) {
      keepTraining();
      // The trainer runs between frames, as in the app's paced loop, so a frame starts with
      // trees in flight.
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    // As the app's loop draws a frame: with the cores to itself, the training parked at its
    // next tree (core/foreground.hpp).
    const ForegroundTurn turn;
    const auto t0 = Clock::now();
    p.beginFrame(0);
    draw();
    const auto t1 = Clock::now();
    p.endFrame();
    const auto t2 = Clock::now();
    p.finish();
    const auto t3 = Clock::now();
    const double s = std::chrono::duration<double>(t3 - t0).count();
    state.SetIterationTime(s);
    ms.push_back(1000 * s);
    parts.add(t0, t1, t2, t3);
    busy += a.trainer()->busy() ? 1 : 0;
  }
  parts.report(state, tab);
  profileDrawLists(tab);
  const ThreadCpu cpu1 = threadCpu();
  state.counters["ui_cpu_ms"] = 1000 * (cpu1.ui - cpu0.ui) / double(ms.size());
  state.counters["raster_cpu_ms"] = 1000 * (cpu1.raster - cpu0.raster) / double(ms.size());
  std::vector<double> sorted = ms;
  std::sort(sorted.begin(), sorted.end());
  state.counters["mean_ms"] = std::accumulate(ms.begin(), ms.end(), 0.0) / double(ms.size());
  state.counters["p95_ms"] =
      sorted[std::min(sorted.size() - 1, size_t(0.95 * double(sorted.size())))];
  state.counters["max_ms"] = sorted.back();
  state.counters["training_frac"] = double(busy) / double(ms.size());
}

// The heat map alone: the FSR map's own request at 1280x800 (captured from the app) rendered
// with new readings every iteration, + glFinish. "coarse" is what the view uses (the field on
// a grid every sigma/6, then the colour pass at the on-screen size); "per_pixel_half" is the
// peer: the Gaussians evaluated at every pixel of a texture of half the on-screen size
// (magnified by ImGui).
views::HeatmapRequest heatmapTemplate;

void heatmapBench(benchmark::State& state, bool perPixel) {
  app::Platform& p = *session->platform;
  p.beginFrame(0);  // a current context and a frame to render inside, as in the app
  views::HeatmapRenderer renderer;
  views::HeatmapRequest r = heatmapTemplate;
  if (perPixel) {  // the peer: Gaussians at every pixel of a half-size texture
    r.fieldPitch = 0;
    r.width = std::max(8, r.width / 2);
    r.height = std::max(8, r.height / 2);
  }
  auto readings = [&](int frame) {
    for (size_t i = 0; i < r.sensors.size(); ++i)
      r.sensors[i].value = 0.5f + 0.5f * std::sin(0.37f * float(i) + 0.05f * float(frame));
  };
  int frame = 0;
  for (int i = 0; i < 10; ++i) {  // llvmpipe's JIT of the shaders
    readings(frame++);
    renderer.render(r);
  }
  p.finish();
  std::vector<double> ms;
  const ThreadCpu cpu0 = threadCpu();
  for (auto _ : state) {
    readings(frame++);
    const auto t0 = Clock::now();
    renderer.render(r);
    p.finish();
    const double s = std::chrono::duration<double>(Clock::now() - t0).count();
    state.SetIterationTime(s);
    ms.push_back(1000 * s);
  }
  const ThreadCpu cpu1 = threadCpu();
  p.endFrame();  // close the frame
  state.counters["ui_cpu_ms"] = 1000 * (cpu1.ui - cpu0.ui) / double(ms.size());
  state.counters["raster_cpu_ms"] = 1000 * (cpu1.raster - cpu0.raster) / double(ms.size());
  state.counters["mean_ms"] = std::accumulate(ms.begin(), ms.end(), 0.0) / double(ms.size());
  const views::FieldGrid g = views::fieldGridFor(r);
  state.counters["field_texels"] = double(g.width) * g.height;
  state.counters["pixels"] = double(r.width) * r.height;
  state.counters["passes"] = renderer.passes();
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  const auto t0 = Clock::now();
  Session s;
  s.study = std::make_shared<const Study>(app::openStudyOrDefault(""));
  s.platform = app::createHeadlessPlatform(app::screenshotPlatformOptions(1280, 800, 1));
  s.app = std::make_unique<app::App>(*s.platform, s.study, "", s.full);
  session = &s;
  // Something to show: a quick analysis (50 trees) through the app's own trainer; the views then
  // draw real results (26x26 gesture matrix, loss tables, fusion curves) in both groups.
  AnalysisOptions quick = s.full;
  quick.forest.trees = 50;
  s.app->commands().push(views::RetrainCommand{quick});
  s.platform->beginFrame(0);
  s.app->frame();
  s.platform->endFrame();
  s.app->trainer()->waitIdle(std::chrono::seconds(600));
  std::fprintf(stderr,
               "bench_frame: study + %d-tree analysis ready in %.1f s; %d frames per case\n",
               quick.forest.trees, std::chrono::duration<double>(Clock::now() - t0).count(),
               framesPerCase());
  if (!s.app->trainer()->latest()) {
    std::fprintf(stderr, "bench_frame: the analysis failed: %s\n",
                 s.app->trainer()->status().message.c_str());
    return 1;
  }
  // The FSR map's heat-map request at this size, for the heat-map benchmarks.
  s.app->commands().push(views::SelectTabCommand{"fsr_map"});
  for (int i = 0; i < 3; ++i) {
    s.platform->beginFrame(0);
    s.app->frame();
    s.platform->endFrame();
  }
  if (s.app->heatmap()) heatmapTemplate = s.app->heatmap()->lastRequest();
  std::fprintf(stderr, "bench_frame: FSR heat map %dx%d px, %zu sensors, sigma %.4f m\n",
               heatmapTemplate.width, heatmapTemplate.height, heatmapTemplate.sensors.size(),
               heatmapTemplate.sigma);
  const int n = framesPerCase();
  for (bool training : {false, true})
    for (const char* tab : {"empty", "fsr_map", "fsr_map_paused", "confusion", "losses", "fusion",
                            "features", "all", "live", "dashboard"})
      benchmark::RegisterBenchmark(
          (std::string("BM_Frame1280x800/") + (training ? "training/" : "idle/") + tab).c_str(),
          [tab = std::string(tab), training](benchmark::State& st) {
            frameBench(st, tab, training);
          })
          ->UseManualTime()
          ->Iterations(n)
          ->Unit(benchmark::kMillisecond);
  for (bool perPixel : {false, true})
    benchmark::RegisterBenchmark(
        (std::string("BM_Heatmap/") + (perPixel ? "per_pixel_half" : "coarse")).c_str(),
        [perPixel](benchmark::State& st) { heatmapBench(st, perPixel); })
        ->UseManualTime()
        ->Iterations(n)
        ->Unit(benchmark::kMillisecond);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  s.app->commands().push(views::CancelTrainingCommand{});
  s.platform->beginFrame(0);
  s.app->frame();
  s.platform->endFrame();
  s.app.reset();  // joins the trainer before the GL context goes away
  s.platform.reset();
  return 0;
}
