// Live recognition cost (docs/live.md): the time one frame takes from decode to updated
// probabilities, as a function of how long the current touch is, with the paper's 500-tree forests
// (emotion + gesture) trained on the simulated default study. bench/live_latency.sh measures the
// same path end to end over loopback sockets (p50/p99 from frame arrival).
#include <benchmark/benchmark.h>

#include <memory>

#include "core/live/recognizer.hpp"
#include "core/live/stream_protocol.hpp"
#include "core/live/virtual_robot.hpp"
#include "core/simulator/simulator.hpp"

namespace ta {
namespace {

struct Shared {
  Study study;
  std::shared_ptr<const LiveModel> model;
  Shared() {
    study = simulateStudy({});
    LiveTrainOptions o;
    o.forest.trees = 500;
    model = std::make_shared<const LiveModel>(trainLiveModel(study, o));
  }
};
Shared& shared() {
  static Shared s;
  return s;
}

// A frame that keeps the touch going (all channels pressed, shifting so features change).
Frame touchFrame(const Study& study, uint32_t seq) {
  const Trial& t = study.trials[0];
  Frame f;
  f.sequence = seq;
  f.timestampUs = uint64_t(seq) * 20000;
  const int64_t row = seq % t.samples();
  f.pressure.resize(size_t(study.layout.channelCount()));
  for (int c = 0; c < study.layout.channelCount(); ++c)
    f.pressure[size_t(c)] = t.pressure(row, c) + 200.0f;
  f.accel = {t.accel(row, 0), t.accel(row, 1), t.accel(row, 2)};
  return f;
}

// Per-frame update during a touch that has lasted state.range(0) seconds (window = whole touch).
void BM_UpdateAtTouchLength(benchmark::State& state) {
  Shared& s = shared();
  LiveRecognizer r(s.model);
  const int64_t frames = int64_t(state.range(0) * s.model->sampleRate);
  uint32_t seq = 0;
  for (; seq < uint32_t(frames); ++seq)
    r.push(touchFrame(s.study, seq));
  // 20 more frames: the touch grows by 0.4 s at most, negligible against its length.
  for (auto _ : state)
    benchmark::DoNotOptimize(r.push(touchFrame(s.study, seq++)));
  state.counters["touch_s"] = double(state.range(0));
}
BENCHMARK(BM_UpdateAtTouchLength)
    ->Arg(1)
    ->Arg(5)
    ->Arg(10)
    ->Arg(20)
    ->Arg(40)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(20);

// The same with a 5 s sliding window: cost no longer grows with the touch.
void BM_UpdateWindowed(benchmark::State& state) {
  Shared& s = shared();
  LiveOptions o;
  o.windowSeconds = 5;
  LiveRecognizer r(s.model, o);
  uint32_t seq = 0;
  for (; seq < uint32_t(state.range(0) * 50); ++seq)
    r.push(touchFrame(s.study, seq));
  for (auto _ : state)
    benchmark::DoNotOptimize(r.push(touchFrame(s.study, seq++)));
  state.counters["touch_s"] = double(state.range(0));
}
BENCHMARK(BM_UpdateWindowed)->Arg(40)->Unit(benchmark::kMillisecond);

// Decoding alone: frames per second the binary decoder sustains (56 FSR + accel frames).
void BM_DecodeFrames(benchmark::State& state) {
  std::vector<uint8_t> bytes;
  for (uint32_t i = 0; i < 1000; ++i)
    encodeFrame(touchFrame(shared().study, i), bytes);
  std::vector<Frame> out;
  for (auto _ : state) {
    FrameDecoder d;
    out.clear();
    d.feed(bytes, out);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(int64_t(state.iterations()) * 1000);
}
BENCHMARK(BM_DecodeFrames);

// The whole virtual-robot stream of 20 trials through the recogniser: frames per second.
void BM_StreamThroughRecognizer(benchmark::State& state) {
  Shared& s = shared();
  uint64_t frames = 0;
  for (auto _ : state) {
    VirtualRobotOptions vo;
    for (int i = 0; i < 20; ++i)
      vo.trials.push_back(i);
    VirtualRobot robot(s.study, vo);
    LiveRecognizer r(s.model);
    Frame f;
    while (robot.next(f))
      r.push(f), ++frames;
  }
  state.SetItemsProcessed(int64_t(frames));
}
BENCHMARK(BM_StreamThroughRecognizer)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
}  // namespace ta

BENCHMARK_MAIN();
