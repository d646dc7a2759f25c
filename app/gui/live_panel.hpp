#pragma once
// The GUI's Live mode: controls (model file or "train on this study", listening address,
// start/stop, early-recognition chart) around views::LiveView. Hook into the app with a member
// `LivePanel live_;` and, in a tab: `live_.draw(ctx.study, ctx.scale);` (UI thread only).
#include <future>
#include <memory>
#include <string>

#include "app/live/session.hpp"
#include "core/study.hpp"
#include "views/live_view.hpp"

namespace ta::app {

// Writes the Live view's decisions (touch, seconds, emotion, gesture, probability) and, when the
// stream carried them, the true labels and each verdict (right, near miss, wrong) as CSV,
// atomically; returns the message the panel shows.
std::string saveSession(const views::LiveSnapshot& session, const std::string& path);

class LivePanel {
 public:
  LivePanel();
  ~LivePanel();
  void draw(const std::shared_ptr<const Study>& study, float scale);
  // Starts listening with a model (for scripted use and tests); throws on a bad address.
  void start(std::shared_ptr<const LiveModel> model, const std::string& address);
  void stop();
  // The running session's latest snapshot; after Stop, the stopped session's last one (kept on
  // screen for review until the next Start).
  std::shared_ptr<const views::LiveSnapshot> snapshot() const;
  bool streaming() const { return session_ != nullptr; }
  // Training a live model or measuring early recognition in the background.
  bool busy() const { return training_.valid() || earlyJob_.valid(); }

 private:
  void poll();

  char modelPath_[512] = "";
  char address_[128] = "udp://127.0.0.1:9750";
  std::string message_;
  std::shared_ptr<const LiveModel> model_;
  std::unique_ptr<LiveSession> session_;
  std::shared_ptr<const views::LiveSnapshot> stopped_;  // the last session, for review
  std::future<std::shared_ptr<const LiveModel>> training_;
  std::future<std::shared_ptr<const EarlyRecognitionResult>> earlyJob_;
  std::shared_ptr<const EarlyRecognitionResult> early_;
  views::LiveView view_;
};

}  // namespace ta::app
