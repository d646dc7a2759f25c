#pragma once
// The self-running demo's engine: the virtual robot plays a held-out participant's touches into a
// LiveRecognizer at the pace of a real robot, and at any moment says what the Live view shows (a
// LiveSnapshot, as a LiveSession publishes it) and what is happening, in a caption. Loops when
// the touches run out. Used by `touchaffect demo` (in a window, or headless frames) and by
// `screenshot --animate SECONDS --view live`.
#include <memory>
#include <string>
#include <vector>

#include "core/live/recognizer.hpp"
#include "core/live/virtual_robot.hpp"
#include "core/study.hpp"
#include "views/demo_view.hpp"

namespace ta::app {

struct DemoPlayerOptions {
  std::vector<int> trials;   // played in order, then again (trial indices of the study)
  double restSeconds = 2.0;  // between touches (longer than the segmenter's 1.5 s offset)
  LiveOptions live;
};

class DemoPlayer {
 public:
  DemoPlayer(std::shared_ptr<const Study> study, std::shared_ptr<const LiveModel> model,
             DemoPlayerOptions options);
  ~DemoPlayer();

  // Plays `seconds` of the stream (frames at the study's sample rate).
  void advance(double seconds);
  double streamSeconds() const { return seconds_; }
  // What the screen shows now.
  views::DemoFrame frame() const;
  int touchesDecided() const { return int(truths_.size()); }
  int touchesRight() const { return right_; }

 private:
  void restart();
  void push(const Frame& frame);
  std::string detail() const;

  std::shared_ptr<const Study> study_;
  std::shared_ptr<const LiveModel> model_;
  DemoPlayerOptions options_;
  std::unique_ptr<VirtualRobot> robot_;
  std::unique_ptr<LiveRecognizer> recognizer_;
  views::LiveSnapshot state_;  // published as a copy by frame()
  std::vector<int> truths_;    // the played trial of each decided touch
  int right_ = 0;
  int trial_ = -1, lastTrial_ = -1;
  int historyTouch_ = -1;  // the touch emotionHistory belongs to
  double seconds_ = 0, owed_ = 0;
};

// What a live snapshot shows, in a sentence: waiting, a touch beginning, the grid leaning to an
// emotion during the touch, the decision once it ended.
std::string demoCaption(const views::LiveSnapshot& snapshot);

// A player on `study` ready to run: a live model of `trees` trees per forest trained on every
// participant but the last one, whose touches (up to `touches`, different emotions) it plays.
// Throws InputError when the study cannot have one (no emotions, a single participant).
std::unique_ptr<DemoPlayer> makeDemoPlayer(std::shared_ptr<const Study> study, int trees,
                                           int touches, uint64_t seed);

}  // namespace ta::app
