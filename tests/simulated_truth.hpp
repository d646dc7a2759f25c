#pragma once
// The simulator's own ground truth for the tests that explain results: its calibration says which
// part of a touch an emotion shapes. Emotion acting only through the robot's motion (energy,
// fidget, tilt) makes the accelerometer's features informative; acting only through pressure
// (force, tempo, smoothness, where), the pressure channels'.
#include "core/evaluation/analysis.hpp"
#include "core/simulator/model.hpp"

namespace ta::testing {

inline sim::Calibration motionOnly() {
  sim::Calibration c;
  c.arousalForce = c.valenceForce = c.arousalTempo = c.arousalTravel = 0;
  c.valenceJitter = c.valenceTremor = c.arousalTremor = 0;
  c.blockForceSd = c.blockTempoSd = c.blockRegionSd = 0;
  c.arousalEnergy = 1.5;
  return c;
}

inline sim::Calibration pressureOnly() {
  sim::Calibration c;
  c.arousalEnergy = c.arousalFidget = 0;
  c.blockEnergySd = c.blockTiltSd = 0;
  c.arousalForce = 1.5;
  return c;
}

// A small simulated study under `calibration` (8 participants, gesture choice independent of the
// emotion) and its pooled affect analysis with importance.
inline Analysis simulatedAnalysis(const sim::Calibration& calibration) {
  SimulatorOptions so;
  so.participants = 8;
  so.scale = 0.6;
  so.gestureChoiceStrength = 0;  // which gesture is chosen says nothing of the emotion
  so.threads = 2;
  const Study study = sim::simulateStudyWith(so, calibration, nullptr);
  AnalysisOptions o;
  o.forest.trees = 60;
  o.forest.threads = 2;
  o.features.threads = 2;
  o.folds = 5;
  o.individual = false;
  o.gestures = false;
  o.explain.lopo = false;
  o.explain.importanceTrees = 60;
  return analyzeStudy(study, o);
}

}  // namespace ta::testing
