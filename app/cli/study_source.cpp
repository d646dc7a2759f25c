#include "app/cli/study_source.hpp"

#include <iostream>

#include "app/cli/common_options.hpp"
#include "io/open_study.hpp"

namespace ta::app {

ta::Study openStudyOrDefault(const std::string& pathOrEmpty, const ta::SimulatorOptions& options) {
  if (pathOrEmpty.empty()) {
    std::cerr << "simulating the default study (seed " << options.seed << ")...\n";
    return ta::simulateStudy(options);
  }
  return ta::io::openStudy(pathOrEmpty);
}

void addSimulatorOptions(CLI::App& sub, ta::SimulatorOptions& o, const std::string& group) {
  sub.add_option("--seed", o.seed, "Simulation seed (same seed, same study)")
      ->transform(seedRange())
      ->group(group);
  sub.add_option("--participants", o.participants, "Number of participants")
      ->transform(integerIn(1, kMaxParticipants))
      ->group(group);
  sub.add_option("--scale", o.scale,
                 "Trials multiplier: each performed (participant, emotion, gesture) is recorded "
                 "floor(K) times, plus once more with probability frac(K)")
      ->transform(numberIn(0.0, 100.0))
      ->group(group);
  sub.add_option("--sample-rate", o.sampleRate, "Sample rate, Hz")
      ->transform(numberIn(5.0, 2000.0, "Hz"))
      ->group(group);
  sub.add_option("--affect-strength", o.affectStrength,
                 "How much emotion shapes the touch (1 = calibrated, 0 = not at all)")
      ->transform(numberIn(0.0, 10.0))
      ->group(group);
  sub.add_option("--gesture-choice", o.gestureChoiceStrength,
                 "How much emotion shapes which gestures people choose (1 = calibrated)")
      ->transform(numberIn(0.0, 10.0))
      ->group(group);
  sub.add_option("--sensors", o.sensorCount, "FSRs on the body (56 = the Haptic Creature)")
      ->transform(integerIn(1, 4096))
      ->group(group);
  sub.add_option("--sensor-size", o.sensorSize, "FSR pick-up radius multiplier (coverage)")
      ->transform(numberIn(0.01, 10.0))
      ->group(group);
  sub.add_option("--noise", o.noise, "Sensor noise multiplier (FSR and accelerometer)")
      ->transform(numberIn(0.0, 100.0))
      ->group(group);
  sub.add_option("--dead-sensors", o.deadSensors, "FSRs that read nothing")
      ->transform(integerIn(0, 4096))
      ->group(group);
  sub.add_option("--weak-sensors", o.weakSensors, "FSRs with a low gain (30..60%)")
      ->transform(integerIn(0, 4096))
      ->group(group);
  sub.add_option("--participant-variability", o.participantVariability,
                 "Spread between people (force, tempo, preferences, expression; 1 = calibrated)")
      ->transform(numberIn(0.0, 10.0))
      ->group(group);
  sub.add_option("--trial-variability", o.trialVariability,
                 "Spread between repetitions by one person (1 = calibrated)")
      ->transform(numberIn(0.0, 10.0))
      ->group(group);
  sub.add_option("--negative-distinctness", o.negativeDistinctness,
                 "How distinctly negative-valence emotions are expressed, relative to the "
                 "calibrated default")
      ->transform(numberIn(0.0, 10.0))
      ->group(group);
  sub.add_flag("!--no-accelerometer", o.accelerometer, "Simulate without the accelerometer")
      ->group(group);
  sub.add_option("--sim-threads", o.threads, "Simulation threads (0 = all cores)")
      ->transform(integerIn(0, 1024))
      ->group(group);
}

}  // namespace ta::app
