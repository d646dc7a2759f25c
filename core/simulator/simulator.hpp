#pragma once
// The simulated Haptic Creature study: a generative "digital twin" of Altun & MacLean (2015).
// A lap-sized pet body with FSRs and an accelerometer, 26 gestures with their own spatial and
// temporal signatures, emotions that shape force, tempo, smoothness and gesture choice, and
// participants who differ. Calibrated so that the paper's pipeline measures roughly what the
// paper measured (docs/simulator.md, docs/calibration.md).
#include <cstdint>
#include <string>

#include "core/progress.hpp"
#include "core/study.hpp"

namespace ta {

struct SimulatorOptions {
  uint64_t seed = 1;
  int participants = 31;
  double scale = 1.0;      // trials multiplier: each performed (participant, emotion, gesture)
                           // is recorded floor(scale) times plus once more with p = frac(scale)
  double sampleRate = 50;  // Hz

  // Knobs a researcher turns ("what would we measure if ...?"). 1 = the calibrated default.
  double affectStrength = 1.0;          // how much emotion shapes the touch (0 = not at all)
  double gestureChoiceStrength = 1.0;   // how much emotion shapes which gestures are chosen
  int sensorCount = 56;                 // FSRs over the body (coverage density: 112, 224, ...)
  double sensorSize = 1.0;              // FSR effective pick-up radius multiplier (coverage)
  double noise = 1.0;                   // sensor noise multiplier (FSR and accelerometer)
  int deadSensors = 2;                  // FSRs that read nothing
  int weakSensors = 4;                  // FSRs with a low gain (30..60%)
  double participantVariability = 1.0;  // spread of force, tempo, preferences between people
  double trialVariability = 1.0;        // spread between repetitions of one person's gesture
  double negativeDistinctness = 1.0;    // how distinctly negative-valence emotions are expressed
                                        // relative to the calibrated default (which is < positive)
  bool accelerometer = true;
  double meanDuration = 8.8;  // s, of the lognormal duration model (clipped to >= minDuration)
  double sdDuration = 4.8;    // s
  double minDuration = 1.0;   // s

  int threads = 0;  // 0 = hardware concurrency; the result does not depend on it
};

// The whole study: layout, vocabularies, participants, survey, trials. Deterministic in the
// options (byte-identical for any thread count). Throws std::invalid_argument for bad options.
// Reports one step per trial to `progress` and throws Cancelled when it is cancelled.
Study simulateStudy(const SimulatorOptions& options = {}, Progress* progress = nullptr);

// Only the sensor layout (for a given sensorCount): regions, 3-D positions and the 2-D unfolding.
SensorLayout simulatedLayout(const SimulatorOptions& options = {});

// "seed=1 participants=31 scale=1 ..." — recorded in Study::description.
std::string describeOptions(const SimulatorOptions& options);

}  // namespace ta
