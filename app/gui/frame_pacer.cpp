#include "app/gui/frame_pacer.hpp"

#include <algorithm>
#include <cstdio>
#include <thread>

namespace ta::app {
namespace {

FramePacer::Stats statsOf(const std::vector<double>& ms) {
  FramePacer::Stats s;
  s.frames = int(ms.size());
  if (ms.empty()) return s;
  for (double v : ms)
    s.meanMs += v, s.maxMs = std::max(s.maxMs, v);
  s.meanMs /= double(ms.size());
  std::vector<double> sorted = ms;
  const size_t k = std::min(sorted.size() - 1, size_t(0.95 * double(sorted.size())));
  std::nth_element(sorted.begin(), sorted.begin() + std::ptrdiff_t(k), sorted.end());
  s.p95Ms = sorted[k];
  return s;
}

}  // namespace

const char* activityName(Activity activity) {
  switch (activity) {
    case Activity::Idle:
      return "idle";
    case Activity::Loading:
      return "loading";
    case Activity::Training:
      return "training";
    case Activity::Playing:
      return "playing";
    case Activity::Recording:
      return "recording";
  }
  return "?";
}

double FramePacer::beforeFrame(Activity activity) {
  const auto now = Clock::now();
  const double sinceLast = std::chrono::duration<double>(now - lastFrame_).count();
  const double minInterval = 1.0 / options_.maxFps;
  if (sinceLast < minInterval)
    std::this_thread::sleep_for(std::chrono::duration<double>(minInterval - sinceLast));
  lastFrame_ = Clock::now();
  if (eventFrames_ > 0) {
    --eventFrames_;
    return 0;
  }
  switch (activity) {
    case Activity::Playing:
    case Activity::Recording:
      return std::max(0.0, 1.0 / options_.playingFps - minInterval);
    case Activity::Loading:
      return 1.0 / options_.busyFps;
    case Activity::Training:
      return 1.0 / options_.trainingFps;
    case Activity::Idle:
      break;
  }
  return options_.idleSeconds;
}

void FramePacer::afterWait(double waited, double allowed) {
  if (allowed > 0 && waited < allowed * 0.9) eventFrames_ = options_.framesAfterEvent;
}

void FramePacer::record(Activity activity, double ms) {
  all_.push_back(ms);
  byActivity_[int(activity)].push_back(ms);
}

FramePacer::Stats FramePacer::stats() const {
  return statsOf(all_);
}

FramePacer::Stats FramePacer::stats(Activity activity) const {
  return statsOf(byActivity_[int(activity)]);
}

std::string FramePacer::summary() const {
  auto part = [](const char* name, const Stats& s) {
    char buf[128];
    std::snprintf(buf, sizeof buf, "%s%s%d frames, mean %.2f ms, p95 %.2f ms, max %.2f ms", name,
                  *name ? ": " : "", s.frames, s.meanMs, s.p95Ms, s.maxMs);
    return std::string(buf);
  };
  std::string out = part("", stats());
  for (Activity a : {Activity::Loading, Activity::Training, Activity::Idle, Activity::Playing,
                     Activity::Recording})
    out += "; " + part(activityName(a), stats(a));
  return out;
}

double FramePacer::recentMeanMs(size_t n) const {
  if (all_.empty()) return 0;
  n = std::min(n, all_.size());
  double sum = 0;
  for (size_t i = all_.size() - n; i < all_.size(); ++i)
    sum += all_[i];
  return sum / double(n);
}

}  // namespace ta::app
