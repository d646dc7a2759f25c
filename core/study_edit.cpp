#include "core/study_edit.hpp"

#include "core/error.hpp"

namespace ta {
namespace {

SignalMatrix stacked(const SignalMatrix& head, const SignalMatrix& kept, const SignalMatrix& tail) {
  SignalMatrix out(head.rows() + kept.rows() + tail.rows(), kept.cols());
  if (out.cols() == 0) return out;
  if (head.rows()) out.topRows(head.rows()) = head;
  out.middleRows(head.rows(), kept.rows()) = kept;
  if (tail.rows()) out.bottomRows(tail.rows()) = tail;
  return out;
}

// Rows [first, end) of m, or m's 0 rows when it has none (no accelerometer).
SignalMatrix rows(const SignalMatrix& m, int64_t first, int64_t end) {
  if (m.rows() == 0) return SignalMatrix(0, m.cols());
  return m.middleRows(first, end - first);
}

}  // namespace

int64_t recordedSamples(const Trial& t) {
  return t.samples() +
         (t.trimmed ? t.trimmed->headPressure.rows() + t.trimmed->tailPressure.rows() : 0);
}

int64_t trimFirst(const Trial& t) {
  return t.trimmed ? t.trimmed->headPressure.rows() : 0;
}

bool isTrimmed(const Trial& t) {
  return bool(t.trimmed);
}

SignalMatrix recordedPressure(const Trial& t) {
  if (!t.trimmed) return t.pressure;
  return stacked(t.trimmed->headPressure, t.pressure, t.trimmed->tailPressure);
}

SignalMatrix recordedAccel(const Trial& t) {
  if (!t.trimmed || t.accel.rows() == 0) return t.accel;
  return stacked(t.trimmed->headAccel, t.accel, t.trimmed->tailAccel);
}

void trimTrial(Trial& t, int64_t first, int64_t end, const std::string& where) {
  const int64_t total = recordedSamples(t);
  if (first < 0 || end > total || end - first < kMinTrimmedSamples)
    throw InputError(where, "a range of at least " + std::to_string(kMinTrimmedSamples) +
                                " frames within the trial's " + std::to_string(total) +
                                " recorded frames (0.." + std::to_string(total - 1) + "), got " +
                                std::to_string(first) + ".." + std::to_string(end - 1));
  const SignalMatrix pressure = recordedPressure(t), accel = recordedAccel(t);
  if (first == 0 && end == total) {
    t.pressure = pressure;
    t.accel = accel;
    t.trimmed.reset();
    return;
  }
  auto cut = std::make_shared<TrimmedFrames>();
  cut->headPressure = rows(pressure, 0, first);
  cut->tailPressure = rows(pressure, end, total);
  cut->headAccel = rows(accel, 0, first);
  cut->tailAccel = rows(accel, end, total);
  t.pressure = rows(pressure, first, end);
  t.accel = rows(accel, first, end);
  t.trimmed = std::move(cut);
}

void untrimTrial(Trial& t) {
  if (!t.trimmed) return;
  t.pressure = recordedPressure(t);
  t.accel = recordedAccel(t);
  t.trimmed.reset();
}

}  // namespace ta
