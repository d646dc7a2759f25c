#pragma once
// Internals of the simulator shared by its .cpp files: random streams, the body, the sensor
// model and the gesture synthesiser. Not part of the public API (see core/simulator/simulator.hpp).
#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "core/random.hpp"
#include "core/simulator/simulator.hpp"
#include "core/study.hpp"

namespace ta::sim {

// ---------------------------------------------------------------- random numbers
// SplitMix64 to derive seeds, xoshiro256** for the streams: fast, and identical on every
// platform (std:: distributions are implementation-defined, so we write our own).
// A seed for stream (a, b, c) of the study seed: distinct purposes use distinct `a` tags.
inline uint64_t deriveSeed(uint64_t seed, uint64_t a, uint64_t b = 0, uint64_t c = 0) {
  uint64_t s = seed;
  uint64_t h = splitmix64(s);
  s = h ^ (a * 0xD1B54A32D192ED03ull);
  h = splitmix64(s);
  s = h ^ (b * 0x8CB92BA72F3D8DD7ull);
  h = splitmix64(s);
  s = h ^ (c * 0xABC98388FB8FAC03ull);
  return splitmix64(s);
}

// The project's xoshiro256** stream (core/random.hpp) with the distributions the model draws from.
class Rng {
 public:
  explicit Rng(uint64_t seed) : stream_(seed) {}
  uint64_t next() { return stream_.next(); }
  double uniform() { return stream_.uniform(); }  // [0, 1)
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  int below(int n) { return int(uniform() * n); }  // [0, n)
  bool chance(double p) { return uniform() < p; }
  // Marsaglia polar method; deterministic everywhere.
  double normal() {
    if (haveSpare_) {
      haveSpare_ = false;
      return spare_;
    }
    double u, v, q;
    do {
      u = 2 * uniform() - 1;
      v = 2 * uniform() - 1;
      q = u * u + v * v;
    } while (q >= 1 || q == 0);
    const double f = std::sqrt(-2 * std::log(q) / q);
    spare_ = v * f;
    haveSpare_ = true;
    return u * f;
  }
  double normal(double mean, double sd) { return mean + sd * normal(); }
  double lognormalFactor(double sd) { return std::exp(sd * normal()); }  // median 1

 private:
  ta::Rng stream_;
  bool haveSpare_ = false;
  double spare_ = 0;
};

// Stream tags for deriveSeed.
enum StreamTag : uint64_t {
  kParticipantStream = 1,
  kSurveyStream = 2,
  kProtocolStream = 3,
  kTrialStream = 4,
  kSensorStream = 5,
};

// ---------------------------------------------------------------- the body
enum class Region { Head, Neck, Back, Flanks, Rump, Chest };
constexpr int kRegionCount = 6;
const char* regionName(Region r);

// Body surface: an ellipsoid of semi-axes kBodyA (length, x: head +), kBodyB (width, y), kBodyC
// (height, z) resting on the lap (z = 0 at the bottom). A point is addressed by u in [-1, 1] along
// the body and phi the angle around it (0 = top, +pi/2 = left flank, pi = belly).
constexpr double kBodyA = 0.20, kBodyB = 0.12, kBodyC = 0.09;
constexpr double kUnfoldRadius = 0.105;  // m per radian of phi in the 2-D unfolding

struct SurfacePoint {
  double x = 0, y = 0;  // unfolded 2-D pelt coordinates, metres (x = kBodyA * u, y = phi * R)
  double z = 0;         // height above the lap, metres
  double nx = 0, ny = 0, nz = 1;  // outward unit normal (3-D)
};
SurfacePoint surfacePoint(double u, double phi);

// A region's patch in (u, phi); regions split across the midline (flanks, chest) are two patches.
struct Patch {
  Region region;
  double u0, u1, phi0, phi1;
};
const std::vector<Patch>& bodyPatches();

struct Sensor {
  float x = 0, y = 0;  // unfolded position
  Region region = Region::Back;
  float gain = 1;    // 1 = nominal, 0 = dead, 0.3..0.6 weak
  float offset = 0;  // resting reading (fur and fabric preload), counts
  float nx = 0, ny = 0, nz = 1;
};

struct Body {
  std::vector<Sensor> sensors;
  SensorLayout layout;
};
Body makeBody(const SimulatorOptions& options);

// ---------------------------------------------------------------- gestures
enum class Pattern {
  Rest,       // sustained pressure, slow drift (contact, hold, hug, cradle, lift, ...)
  Impulses,   // discrete taps at a tempo (pat, tap, poke, kiss, pick)
  Travel,     // a pressure wave travelling along the body (stroke)
  Oscillate,  // back-and-forth over a small area with pressure modulation (rub, scratch, ...)
  Ramps,      // ramp up, hold, release (press, squeeze, grab, push, pull)
  Vibrate,    // small high-frequency tremor (tremble)
};
enum class Motion { None, Hold, Lift, Toss, Swing, Rock, Cradle, Push, Pull, Shake, Jerk };

struct GestureSpec {
  const char* name;
  Pattern pattern;
  Motion motion;
  int hands;          // 1, or 2 = symmetric contacts on both sides
  double radius;      // contact radius, m (fingertip ~0.012, palm ~0.05)
  double force;       // typical peak force per contact, N
  double tempo;       // Hz of the temporal pattern
  double travel;      // m of movement (stroke pass length, rub amplitude, ...)
  double duty;        // fraction of a cycle in contact (impulses, travel) / ramp share (ramps)
  double modulation;  // relative pressure modulation at the tempo (oscillate, rest)
  double irregular;   // timing/amplitude irregularity 0..1
  std::array<double, kRegionCount>
      regions;  // where on the body (head, neck, back, flanks, rump, chest)
  // Survey tendencies: rating mean = popularity + valence * valenceAffinity + arousal *
  // arousalAffinity + comfort (for negative valence, non-high arousal) + emotion offset.
  double popularity, valenceAffinity, arousalAffinity, comfort;
};
const std::vector<GestureSpec>& gestureSpecs();  // in surveyGestures() order
const GestureSpec& gestureSpec(const std::string& name);

// How one performance is carried out: the gesture, shaped by the person and the emotion.
struct Performance {
  const GestureSpec* gesture = nullptr;
  double duration = 8.8;       // s
  double force = 1;            // N per contact at peak
  double tempo = 1;            // Hz
  double travel = 0;           // m
  double energy = 1;           // whole-body motion amplitude multiplier
  double jitter = 0.2;         // timing/amplitude irregularity (valence: negative is jerkier)
  double tremor = 0.05;        // relative fast force fluctuation (smoothness; negative is rougher)
  double handScale = 1;        // contact radius multiplier (hand size)
  double pitch = 0, roll = 0;  // extra tilt of the robot (rad): posture during the block
  double fidget = 0.005;       // g of handling motion (agitation)
  Region region = Region::Back;
  // An incidental second action in the same recording (people stroke while they hold, pat
  // between rubs): its gesture, relative intensity and where.
  const GestureSpec* secondary = nullptr;
  double secondaryScale = 0.5;
  Region secondaryRegion = Region::Back;
};

struct SensorModel {
  double halfForce = 1.6;        // N on one sensor giving half of full scale (FSR divider curve)
  double threshold = 0.08;       // N below which an FSR does not conduct
  double noiseCounts = 1.2;      // ADC and contact noise, counts (times options.noise)
  double pickupRadius = 0.011;   // m, effective FSR area radius through the fur
  double accelNoise = 0.004;     // g
  double accelStep = 1.0 / 256;  // g per count (10-bit, +-2 g)
  double vibrationGain = 0.012;  // g per N of fast force change
};

// The calibrated constants of the person/emotion model (docs/calibration.md). Standard
// deviations are of log-factors unless they are angles (radians).
struct Calibration {
  // Emotion, common to everyone: arousal raises force, tempo and motion energy; negative valence
  // presses harder and is jerkier; positive valence is smoother and more regular.
  double arousalForce = 0.9, arousalTempo = 0.55, arousalEnergy = 0.5, arousalTravel = 0.15;
  double valenceForce = 0.08, valenceJitter = 0.35, valenceTremor = 0.5, arousalTremor = 0.3;
  double negativeDistinct = 0.55, neutralDistinct = 0.8;  // positive = 1
  // A person's own way of expressing one emotion (one recording block): force, tempo, energy,
  // the robot's tilt on the lap or in the arms, and where they touch during the block.
  double blockForceSd = 0.75, blockTempoSd = 0.50, blockEnergySd = 0.50, blockTiltSd = 0.20,
         blockRegionSd = 1.2;
  // Between people.
  double personForceSd = 0.50, personTempoSd = 0.35, personEnergySd = 0.50, personHandSd = 0.20,
         expressivenessSd = 0.35, irregularitySd = 0.3, regionSd = 0.6;
  double gestureStyleSd = 1.0;  // a person's own way of doing each gesture (force, tempo)
  // Between repetitions.
  double trialForceSd = 0.40, trialTempoSd = 0.35, trialEnergySd = 0.4, trialTiltSd = 0.02;
  // Mixing: chance of an incidental second action, drawn from the gestures the person chose
  // for this emotion; its relative intensity range.
  double mixChance = 0.85, mixScaleLo = 0.4, mixScaleHi = 1.1;
  // Handling fidget (g): base, raised by arousal.
  double fidgetBase = 0.006, arousalFidget = 1.2;
};

// Writes one trial's pressure (T x sensors) and accel (T x 3, if enabled) signals.
Study simulateStudyWith(const SimulatorOptions& options, const Calibration& calibration,
                        Progress* progress);

void synthesize(const Performance& perf, const Body& body, const SensorModel& sensorModel,
                const SimulatorOptions& options, Rng& rng, Trial& trial);

}  // namespace ta::sim
