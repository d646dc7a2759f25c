#pragma once
// Frame pacing of the windowed app: how long the main loop may sleep before the next frame, and
// the frame-time statistics it keeps per activity. A frame is drawn at once on an input event, a
// queued command or a published result (each wakes the platform); otherwise at the rate the
// activity needs (playback is smooth, a progress bar is not), and never faster than the cap, so
// that a software rasteriser leaves the cores to the training.
#include <chrono>
#include <string>
#include <vector>

namespace ta::app {

// Recording: a study is being recorded (the Record tab's live FSR map, drawn as smoothly as
// playback).
enum class Activity { Idle, Loading, Training, Playing, Recording };

struct PacingOptions {
  double maxFps = 60;      // the cap, whatever wakes the loop
  double playingFps = 60;  // playback or a live stream on screen
  double busyFps = 10;     // loading: the loading panel only
  // Training: only the progress changes; each frame costs a software rasteriser 10-20 ms of CPU
  // (bench/bench_frame's raster_cpu_ms), taken from the training.
  double trainingFps = 4;
  double idleSeconds = 0.5;  // idle: redraw at least this often (clocks, a stop request)
  int framesAfterEvent = 2;  // ImGui settles hover and popups in the frames after an input
};

class FramePacer {
 public:
  using Clock = std::chrono::steady_clock;
  explicit FramePacer(PacingOptions options = {}) : options_(options) {}

  // Before beginFrame: sleeps out the cap, then returns how long beginFrame may wait for an
  // event (0 = draw at once).
  double beforeFrame(Activity activity);
  // After beginFrame returned: `waited` seconds of the allowed `allowed` ones. Returning early
  // means an event arrived: the next frames follow at the cap.
  void afterWait(double waited, double allowed);
  // The time one frame took (beginFrame excluded), filed under its activity.
  void record(Activity activity, double ms);

  struct Stats {
    int frames = 0;
    double meanMs = 0, p95Ms = 0, maxMs = 0;
  };
  Stats stats() const;                   // every frame
  Stats stats(Activity activity) const;  // the frames of one activity
  // "frames N, mean .. ms, p95 .. ms; loading: ...; training: ...; idle: ...; playing: ...;
  // recording: ..."
  std::string summary() const;
  // The mean of the last `n` frames (the status bar's figure), 0 before any.
  double recentMeanMs(size_t n) const;

 private:
  PacingOptions options_;
  Clock::time_point lastFrame_{};
  int eventFrames_ = 0;
  std::vector<double> all_;
  std::vector<double> byActivity_[5];
};

const char* activityName(Activity activity);

}  // namespace ta::app
