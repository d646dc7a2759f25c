#include "app/live/stream_player.hpp"

#include <algorithm>
#include <chrono>
#include <iostream>
#include <numeric>
#include <random>
#include <thread>

#include "core/error.hpp"
#include "core/live/virtual_robot.hpp"
#include "core/progress.hpp"
#include "io/stream_transport.hpp"

namespace ta::app {

StreamPlayResult playStudy(const Study& study, const StreamPlayOptions& options) {
  const io::StreamAddress address = io::StreamAddress::parse(options.address);
  VirtualRobotOptions robot;
  robot.restSeconds = options.restSeconds;
  robot.seed = options.seed;
  robot.truth = options.truth;
  robot.trials = options.trials;
  if (robot.trials.empty()) {
    const int n = int(study.trials.size());
    if (options.first < 0 || options.first >= std::max(n, 1))
      throw InputError("--first", "a trial index below " + std::to_string(n));
    const int last = options.count > 0 ? std::min(n, options.first + options.count) : n;
    for (int i = options.first; i < last; ++i)
      robot.trials.push_back(i);
  }
  if (robot.trials.empty()) throw InputError(study.name, "at least one trial to stream");
  if (options.shuffle) {
    std::mt19937_64 rng(options.seed);
    std::shuffle(robot.trials.begin(), robot.trials.end(), rng);
  }
  VirtualRobot vr(study, robot);
  auto sender = io::FrameSender::open(address);
  const bool toStdout = address.kind == io::StreamAddress::Kind::Stdio;
  if (!options.quiet)
    std::cerr << "streaming " << robot.trials.size() << " trials (" << vr.totalFrames()
              << " frames at " << vr.sampleRate() << " Hz, speed "
              << (options.speed > 0 ? std::to_string(options.speed) : std::string("max")) << ") to "
              << address.toString() << "\n";

  const auto start = std::chrono::steady_clock::now();
  Frame frame;
  StreamPlayResult result;
  int lastTrial = -1;
  while (vr.next(frame)) {
    if (options.speed > 0) {
      const auto due =
          start +
          std::chrono::duration_cast<std::chrono::steady_clock::duration>(
              std::chrono::duration<double>(double(frame.timestampUs) * 1e-6 / options.speed));
      std::this_thread::sleep_until(due);
    }
    sender->send(frame);
    ++result.frames;
    if (vr.currentTrial() >= 0 && vr.currentTrial() != lastTrial) {
      lastTrial = vr.currentTrial();
      ++result.trials;
      if (!options.quiet) {
        const Trial& t = study.trials[size_t(lastTrial)];
        std::cerr << "trial " << result.trials << " " << t.id << " emotion "
                  << (t.emotion >= 0 ? study.emotions[size_t(t.emotion)].code + " " +
                                           study.emotions[size_t(t.emotion)].name
                                     : std::string("-"))
                  << " gesture " << (t.gesture >= 0 ? study.gestures[size_t(t.gesture)] : "-")
                  << " " << t.duration() << " s\n";
      }
    } else if (vr.currentTrial() < 0) {
      lastTrial = -1;
    }
  }
  if (toStdout) std::cout.flush();
  sender->flush();
  result.seconds = secondsSince(start);
  if (!options.quiet)
    std::cerr << "sent " << result.frames << " frames in " << result.seconds << " s\n";
  return result;
}

}  // namespace ta::app
