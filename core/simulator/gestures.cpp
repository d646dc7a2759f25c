// The 30 surveyed gestures and the synthesis of one performance into FSR and accelerometer
// signals. Similar gestures share a pattern and differ only in degree (CRADLE/HOLD/HUG are all
// sustained two-handed pressure; RUB/MESSAGE/STROKE a palm moving or kneading at ~1 Hz; PAT/TAP
// impulses at 1.5-2.5 Hz), so a recogniser confuses them the way the paper's did.
#include <algorithm>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "core/prefault.hpp"
#include "core/simulator/model.hpp"

namespace ta::sim {

namespace {
constexpr double kPi = std::numbers::pi;
}

const std::vector<GestureSpec>& gestureSpecs() {
  using P = Pattern;
  using M = Motion;
  // regions: head, neck, back, flanks, rump, chest.
  // clang-format off
  static const std::vector<GestureSpec> specs = {
    // name          pattern       motion    hands radius force tempo travel duty  mod   irreg  regions                       pop  val   aro  comfort
    {"CONTACT",     P::Rest,      M::None,   1, 0.050,  3.0, 0.30, 0.000, 0.00, 0.10, 0.30, {1.0, 1.0, 3.0, 2.0, 1.0, 0.5}, 2.55, 0.0, -0.6, 0.6},
    {"CRADLE",      P::Rest,      M::Cradle, 2, 0.070, 10.0, 0.40, 0.000, 0.00, 0.15, 0.30, {0.0, 0.0, 0.5, 2.0, 0.5, 3.0}, 2.40, 0.4, -0.7, 0.7},
    {"FINGER IDLY", P::Oscillate, M::None,   1, 0.012,  1.5, 1.20, 0.020, 0.00, 0.40, 0.80, {1.5, 1.0, 3.0, 1.5, 1.0, 0.5}, 2.30, 0.1, -0.5, 0.2},
    {"GRAB",        P::Ramps,     M::Jerk,   1, 0.040, 18.0, 0.40, 0.000, 0.15, 0.10, 0.50, {0.5, 2.0, 1.0, 2.5, 1.0, 0.5}, 2.00, -0.6, 0.6, 0.0},
    {"HOLD",        P::Rest,      M::Hold,   2, 0.065,  9.0, 0.30, 0.000, 0.00, 0.15, 0.30, {0.0, 0.0, 0.5, 3.0, 0.5, 2.0}, 2.80, 0.2, -0.4, 0.8},
    {"HUG",         P::Rest,      M::Hold,   2, 0.080, 14.0, 0.30, 0.000, 0.00, 0.25, 0.30, {0.0, 0.5, 1.5, 3.0, 0.5, 1.5}, 2.90, 0.6, 0.1, 0.9},
    {"KISS",        P::Impulses,  M::None,   1, 0.025,  3.0, 0.60, 0.010, 0.35, 0.00, 0.50, {4.0, 1.0, 0.3, 0.0, 0.0, 0.0}, 2.00, 0.8, 0.0, 0.0},
    {"LIFT",        P::Rest,      M::Lift,   2, 0.060, 14.0, 0.20, 0.000, 0.00, 0.10, 0.30, {0.0, 0.0, 0.0, 3.0, 0.3, 2.0}, 2.20, 0.3, 0.4, 0.0},
    {"MESSAGE",     P::Oscillate, M::None,   1, 0.050, 11.0, 0.90, 0.015, 0.00, 0.55, 0.40, {0.5, 2.5, 3.0, 1.0, 0.5, 0.0}, 2.30, 0.5, -0.5, 0.3},
    {"NUZZLE",      P::Oscillate, M::None,   1, 0.050,  5.0, 0.60, 0.030, 0.00, 0.30, 0.50, {3.0, 2.0, 0.5, 0.3, 0.0, 0.5}, 2.20, 0.6, -0.3, 0.2},
    {"PAT",         P::Impulses,  M::None,   1, 0.050,  9.0, 1.60, 0.015, 0.25, 0.00, 0.30, {2.0, 0.5, 3.0, 1.0, 1.0, 0.0}, 3.00, 0.5, 0.2, 0.0},
    {"PICK",        P::Impulses,  M::None,   1, 0.010,  4.0, 1.00, 0.020, 0.30, 0.00, 0.80, {0.5, 0.5, 2.0, 2.0, 1.0, 0.5}, 1.60, -0.3, 0.2, 0.0},
    {"POKE",        P::Impulses,  M::None,   1, 0.010,  8.0, 0.90, 0.030, 0.15, 0.00, 0.60, {0.5, 0.5, 1.5, 2.5, 1.5, 0.5}, 1.90, -0.4, 0.5, 0.0},
    {"PRESS",       P::Ramps,     M::None,   1, 0.050, 14.0, 0.25, 0.000, 0.30, 0.10, 0.30, {0.5, 0.5, 3.0, 1.0, 1.0, 0.0}, 2.00, -0.3, 0.0, 0.2},
    {"PULL",        P::Ramps,     M::Pull,   1, 0.035, 12.0, 0.35, 0.000, 0.20, 0.10, 0.50, {1.5, 2.0, 0.5, 1.5, 1.0, 0.0}, 1.80, -0.5, 0.4, 0.0},
    {"PUSH",        P::Ramps,     M::Push,   1, 0.050, 15.0, 0.35, 0.000, 0.20, 0.10, 0.50, {0.5, 0.5, 1.5, 2.0, 2.0, 0.5}, 1.90, -0.7, 0.5, 0.0},
    {"ROCK",        P::Rest,      M::Rock,   2, 0.060,  7.0, 0.70, 0.000, 0.00, 0.15, 0.30, {0.0, 0.0, 0.5, 3.0, 0.5, 1.0}, 2.20, 0.3, -0.5, 0.4},
    {"RUB",         P::Oscillate, M::None,   1, 0.050,  8.0, 1.30, 0.040, 0.00, 0.20, 0.40, {1.0, 1.5, 3.0, 1.5, 1.0, 0.5}, 2.70, 0.4, 0.0, 0.2},
    {"SCRATCH",     P::Oscillate, M::None,   1, 0.015,  5.0, 3.50, 0.012, 0.00, 0.35, 0.50, {2.0, 2.0, 2.0, 1.0, 1.0, 0.5}, 2.30, 0.3, 0.1, 0.0},
    {"SQUEEZE",     P::Ramps,     M::Hold,   2, 0.060, 18.0, 0.50, 0.000, 0.30, 0.10, 0.40, {0.0, 0.5, 0.5, 3.0, 0.5, 1.0}, 2.30, -0.2, 0.5, 0.3},
    {"STROKE",      P::Travel,    M::None,   1, 0.050,  7.0, 0.50, 0.220, 0.75, 0.10, 0.30, {1.0, 1.0, 4.0, 1.0, 0.5, 0.0}, 3.30, 0.7, -0.4, 0.4},
    {"SWING",       P::Rest,      M::Swing,  2, 0.060, 14.0, 0.80, 0.000, 0.00, 0.10, 0.30, {0.0, 0.0, 0.0, 3.0, 0.0, 2.0}, 1.70, 0.6, 0.8, 0.0},
    {"TAP",         P::Impulses,  M::None,   1, 0.020,  5.0, 2.40, 0.015, 0.20, 0.00, 0.30, {2.0, 0.5, 3.0, 1.0, 1.0, 0.0}, 2.40, 0.0, 0.3, 0.0},
    {"TICKLE",      P::Oscillate, M::None,   1, 0.012,  2.0, 6.00, 0.020, 0.00, 0.50, 0.80, {0.5, 1.0, 1.0, 2.0, 0.5, 3.0}, 2.00, 0.7, 0.6, 0.0},
    {"TOSS",        P::Rest,      M::Toss,   2, 0.060, 14.0, 0.50, 0.000, 0.00, 0.10, 0.40, {0.0, 0.0, 0.0, 3.0, 0.0, 2.0}, 1.60, 0.5, 0.9, 0.0},
    {"TREMBLE",     P::Vibrate,   M::None,   1, 0.050,  5.0, 9.00, 0.000, 0.00, 0.15, 0.50, {1.0, 1.0, 3.0, 2.0, 1.0, 0.5}, 1.80, -0.6, 0.2, 0.3},
    // Surveyed but rarely chosen, so they are the four dropped (the paper does not name them).
    {"CONSTRAIN",   P::Rest,      M::Hold,   2, 0.070, 20.0, 0.30, 0.000, 0.00, 0.10, 0.30, {0.0, 0.5, 1.0, 3.0, 0.5, 1.0}, 0.50, -0.5, 0.3, 0.0},
    {"PINCH",       P::Ramps,     M::None,   1, 0.010,  8.0, 0.80, 0.000, 0.20, 0.10, 0.50, {1.0, 1.0, 1.0, 2.0, 1.0, 0.5}, 0.50, -0.5, 0.4, 0.0},
    {"SHAKE",       P::Rest,      M::Shake,  2, 0.060, 15.0, 3.00, 0.000, 0.00, 0.10, 0.40, {0.0, 0.0, 0.0, 3.0, 0.0, 2.0}, 0.60, -0.4, 0.8, 0.0},
    {"SLAP",        P::Impulses,  M::None,   1, 0.060, 25.0, 0.80, 0.020, 0.08, 0.00, 0.50, {1.0, 0.5, 2.0, 2.0, 2.0, 0.0}, 0.50, -0.9, 0.9, 0.0},
  };
  // clang-format on
  return specs;
}

const GestureSpec& gestureSpec(const std::string& name) {
  for (const GestureSpec& g : gestureSpecs())
    if (name == g.name) return g;
  throw std::invalid_argument("simulator: no gesture model for '" + name + "'");
}

namespace {

// 4096 standard normal values: table noise is ~10x cheaper than drawing a normal per sample,
// and 2.2 M x 56 noise values are the bulk of the work.
const std::array<float, 4096>& noiseTable() {
  static const std::array<float, 4096> table = [] {
    std::array<float, 4096> t{};
    Rng rng(0x5EED0F7AB1Eull);
    for (float& v : t)
      v = float(rng.normal());
    return t;
  }();
  return table;
}

double smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3 - 2 * x);
}

// First-order low-pass Gaussian noise (unit variance, time constant tau seconds); the
// innovations come from the normal table (five per 64-bit draw).
void lowpassNoise(Rng& rng, double tau, double dt, std::vector<float>& out) {
  const auto& table = noiseTable();
  const double a = std::exp(-dt / std::max(tau, dt));
  const double b = std::sqrt(1 - a * a);
  double x = rng.normal();
  uint64_t r = 0;
  int left = 0;
  for (float& v : out) {
    if (left == 0) {
      r = rng.next();
      left = 5;
    }
    x = a * x + b * table[r & 4095];
    r >>= 12;
    --left;
    v = float(x);
  }
}

struct Contact {
  std::vector<float> x, y, f;  // per sample: centre (unfolded, m) and force (N)
  const GestureSpec* gesture = nullptr;
  double radius = 0.05;
  double nx = 0, ny = 0, nz = 1;  // surface normal at the anchor
};

// A random point of `region`; `side` +1/-1 picks the left/right patch of split regions.
SurfacePoint anchorIn(Region region, int side, Rng& rng, double* uOut, double* phiOut) {
  std::vector<const Patch*> candidates;
  for (const Patch& p : bodyPatches())
    if (p.region == region) candidates.push_back(&p);
  const Patch* patch = candidates[0];
  if (candidates.size() > 1) {
    patch = nullptr;
    for (const Patch* p : candidates)
      if ((side > 0) == (p->phi0 + p->phi1 > 0)) patch = p;
    if (!patch) patch = candidates[0];
  }
  const double u = rng.uniform(patch->u0, patch->u1);
  double phi = rng.uniform(patch->phi0, patch->phi1);
  // Two-handed holds on an unsplit region: one hand on each side of the midline.
  if (candidates.size() == 1 && side != 0) phi = side * std::max(std::abs(phi), 0.6);
  *uOut = u;
  *phiOut = phi;
  return surfacePoint(u, phi);
}

// One hand's path and force over the trial, by the gesture's pattern (before the envelope).
struct HandStroke {
  const GestureSpec& g;
  double F, tempo, travel, duration, dt, fs, omega, jitter;
  SurfacePoint a;     // where the hand is anchored
  double dx, dy;      // the direction it moves in
  double wander, ph;  // slow wandering of an oscillation; the hand's phase
  const std::vector<float>& drift;
  const std::vector<float>& fast;
  int64_t T;
  Rng& rng;
  Contact& c;

  // Resting (or vibrating) in place.
  void rest() {
    for (int64_t t = 0; t < T; ++t) {
      const double time = double(t) * dt;
      double p = 1 + g.modulation * (0.5 + 0.5 * jitter) * drift[t];
      if (g.pattern == Pattern::Vibrate)
        p += g.modulation * 1.5 * std::sin(omega * time + ph + 0.3 * jitter * drift[t]);
      c.x[t] = float(a.x + 0.006 * drift[t]);
      c.y[t] = float(a.y + 0.006 * fast[t] * 0.2);
      c.f[t] = float(F * std::max(0.0, p));
    }
  }

  void impulses() {
    const double period = 1.0 / tempo;
    double tk = rng.uniform(0, period);
    while (tk < duration) {
      const double width = std::max(2.5 * dt, g.duty * period * rng.lognormalFactor(0.2));
      const double amp = std::max(0.2, 1 + 0.4 * jitter * rng.normal());
      const double px = a.x + rng.normal(0, 0.008 + g.travel),
                   py = a.y + rng.normal(0, 0.008 + g.travel);
      const int64_t t0 = int64_t(std::ceil(tk * fs)),
                    t1 = std::min<int64_t>(T, int64_t((tk + width) * fs) + 1);
      for (int64_t t = std::max<int64_t>(0, t0); t < t1; ++t) {
        const double s = (double(t) * dt - tk) / width;
        if (s < 0 || s > 1) continue;
        c.f[t] = float(F * amp * 0.5 * (1 - std::cos(2 * kPi * s)));
        c.x[t] = float(px);
        c.y[t] = float(py);
      }
      tk += period * std::max(0.35, 1 + 0.5 * jitter * rng.normal());
    }
  }

  void strokes() {
    // Strokes: glide from the head end towards the tail, lift, come back, repeat.
    const double period = 1.0 / tempo;
    double tk = rng.uniform(0, period * 0.5);
    while (tk < duration) {
      const double len = travel * rng.lognormalFactor(0.2);
      const double pass = std::max(4 * dt, g.duty * period * rng.lognormalFactor(0.15));
      const double amp = std::max(0.2, 1 + 0.3 * jitter * rng.normal());
      const double sx = a.x + len / 2 + rng.normal(0, 0.01), sy = a.y + rng.normal(0, 0.01);
      const int64_t t0 = int64_t(std::ceil(tk * fs)),
                    t1 = std::min<int64_t>(T, int64_t((tk + pass) * fs) + 1);
      for (int64_t t = std::max<int64_t>(0, t0); t < t1; ++t) {
        const double s = (double(t) * dt - tk) / pass;
        if (s < 0 || s > 1) continue;
        const double w = 2 * s - 1;
        c.f[t] = float(F * amp * (1 - w * w * w * w));
        c.x[t] = float(sx - len * s * dx);
        c.y[t] = float(sy - len * s * dy);
      }
      tk += period * std::max(0.5, 1 + 0.4 * jitter * rng.normal());
    }
  }

  void oscillate() {
    double phase = ph, wx = 0, wy = 0;
    const double amp = travel;
    for (int64_t t = 0; t < T; ++t) {
      phase += omega * dt * std::max(0.2, 1 + 0.6 * jitter * fast[t]);
      wx += wander * std::sqrt(dt) * rng.normal() - 0.2 * dt * wx;
      wy += wander * std::sqrt(dt) * rng.normal() - 0.2 * dt * wy;
      const double s = std::sin(phase);
      c.x[t] = float(a.x + wx + amp * s * dx);
      c.y[t] = float(a.y + wy + amp * s * dy);
      const double p = 1 + g.modulation * std::sin(phase + kPi / 2) + 0.25 * jitter * drift[t];
      c.f[t] = float(F * std::max(0.0, p));
    }
  }

  void ramps() {
    // Ramp up over duty*period, hold, release, rest; repeat.
    const double period = 1.0 / tempo;
    double tk = rng.uniform(0, period * 0.3);
    while (tk < duration) {
      const double P = period * std::max(0.4, 1 + 0.4 * jitter * rng.normal());
      const double rise = std::max(2 * dt, g.duty * P), hold = 0.55 * P * (1 - g.duty),
                   fall = 0.8 * rise;
      const double amp = std::max(0.2, 1 + 0.3 * jitter * rng.normal());
      const double px = a.x + rng.normal(0, 0.006), py = a.y + rng.normal(0, 0.006);
      const int64_t t0 = int64_t(std::ceil(tk * fs)),
                    t1 = std::min<int64_t>(T, int64_t((tk + rise + hold + fall) * fs) + 1);
      for (int64_t t = std::max<int64_t>(0, t0); t < t1; ++t) {
        const double s = double(t) * dt - tk;
        double v;
        if (s < rise)
          v = smoothstep(s / rise);
        else if (s < rise + hold)
          v = 1 + 0.1 * drift[t];
        else
          v = 1 - smoothstep((s - rise - hold) / fall);
        c.f[t] = float(F * amp * std::max(0.0, v));
        c.x[t] = float(px);
        c.y[t] = float(py);
      }
      tk += P;
    }
  }
};

void addContacts(const GestureSpec& g, double F, double tempo, double travel, Region region,
                 double phase0, const Performance& perf, double duration, double dt, int64_t T,
                 const std::vector<float>& handsOn, Rng& rng, std::vector<Contact>& contacts) {
  const double fs = 1.0 / dt;
  const double omega = 2 * kPi * tempo;
  const double rampOn = std::min(0.6, duration / 4);
  std::vector<float> drift(T), fast(T);
  const double jitter = perf.jitter;
  double u0 = 0, phi0 = 0;
  for (int h = 0; h < g.hands; ++h) {
    Contact& c = contacts.emplace_back();
    c.gesture = &g;
    c.x.assign(T, 0.0f);
    c.y.assign(T, 0.0f);
    c.f.assign(T, 0.0f);
    c.radius = g.radius * perf.handScale;
    const int side = g.hands == 2 ? (h == 0 ? 1 : -1) : 0;
    SurfacePoint a;
    if (h == 0) {
      a = anchorIn(region, side, rng, &u0, &phi0);
    } else {
      // The second hand mirrors the first across the midline, a little offset.
      const double u = std::clamp(u0 + rng.normal(0, 0.05), -0.95, 0.95);
      a = surfacePoint(u, -phi0 + rng.normal(0, 0.08));
    }
    c.nx = a.nx;
    c.ny = a.ny;
    c.nz = a.nz;
    lowpassNoise(rng, 1.5, dt, drift);
    lowpassNoise(rng, 0.04, dt, fast);
    const double dirAngle = g.pattern == Pattern::Oscillate && g.travel < 0.02
                                ? rng.uniform(0, kPi)
                                : rng.normal(0, 0.3);  // rubs and strokes go mostly along the body
    const double dx = std::cos(dirAngle), dy = std::sin(dirAngle);
    const double wander = (g.irregular > 0.6 ? 0.015 : 0.004) * (1 + jitter);
    const double ph = phase0 + h * 0.5;
    HandStroke stroke{g,  F,  tempo,  travel, duration, dt,   fs, omega, jitter, a,
                      dx, dy, wander, ph,     drift,    fast, T,  rng,   c};
    switch (g.pattern) {
      case Pattern::Rest:
      case Pattern::Vibrate:
        stroke.rest();
        break;
      case Pattern::Impulses:
        stroke.impulses();
        break;
      case Pattern::Travel:
        stroke.strokes();
        break;
      case Pattern::Oscillate:
        stroke.oscillate();
        break;
      case Pattern::Ramps:
        stroke.ramps();
        break;
    }
    // Hands arrive and leave; roughness (fast fluctuation); hands off during a toss flight.
    for (int64_t t = 0; t < T; ++t) {
      const double time = double(t) * dt;
      double env = 1;
      if (g.pattern == Pattern::Rest || g.pattern == Pattern::Vibrate ||
          g.pattern == Pattern::Oscillate)
        env = smoothstep(time / rampOn) * smoothstep((duration - time) / rampOn);
      const double rough = 1 + perf.tremor * fast[t];
      c.f[t] = float(std::max(0.0, c.f[t] * env * rough * handsOn[t]));
    }
  }
}

// The FSR curve and the 10-bit ADC of one sample of every sensor: the force above threshold
// through the divider curve, plus the resting reading and noise, rounded half up (by truncation
// after the clamp) to counts in 0..1023; a dead sensor reads 0.
void readSensors(const float* force, const float* noise, const float* offset,
                 const float* fullScale, const float* alive, int n, float noiseSd, float thr,
                 float half, float* row) {
  int i = 0;
#if defined(__SSE2__)
  // Four sensors at a time; the curve's lanes at fe <= 0 are computed and masked off.
  const __m128 vThr = _mm_set1_ps(thr), vHalf = _mm_set1_ps(half), vSd = _mm_set1_ps(noiseSd);
  const __m128 zero = _mm_setzero_ps(), vHalfCount = _mm_set1_ps(0.5f), top = _mm_set1_ps(1023.5f);
  for (; i + 4 <= n; i += 4) {
    const __m128 fe = _mm_sub_ps(_mm_loadu_ps(force + i), vThr);
    const __m128 curve =
        _mm_div_ps(_mm_mul_ps(_mm_loadu_ps(fullScale + i), fe), _mm_add_ps(fe, vHalf));
    __m128 reading = _mm_add_ps(_mm_loadu_ps(offset + i), _mm_mul_ps(vSd, _mm_loadu_ps(noise + i)));
    reading = _mm_add_ps(reading, _mm_and_ps(_mm_cmpgt_ps(fe, zero), curve));
    const __m128 clamped = _mm_min_ps(_mm_max_ps(_mm_add_ps(reading, vHalfCount), zero), top);
    const __m128 counts = _mm_cvtepi32_ps(_mm_cvttps_epi32(clamped));
    _mm_storeu_ps(row + i, _mm_and_ps(_mm_cmpgt_ps(_mm_loadu_ps(alive + i), zero), counts));
  }
#endif
  for (; i < n; ++i) {
    float reading = offset[i] + noiseSd * noise[i];
    const float fe = force[i] - thr;
    if (fe > 0) reading += fullScale[i] * fe / (fe + half);
    row[i] = alive[i] > 0 ? float(int(std::clamp(reading + 0.5f, 0.0f, 1023.5f))) : 0.0f;
  }
}

// The robot's motion over a trial: accelerometer axes (g, body frame, before touch and noise),
// and whether the hands are on the body (a toss takes them off while it flies).
struct BodyMotion {
  std::vector<float> handsOn, ax, ay, az;
  double phase0 = 0;  // the gesture's phase at the start
};

// Off the lap, in the hands: a held orientation. Cradled lies on its side or back.
void holdOrientation(Motion motion, Rng& rng, double& pitch0, double& roll0) {
  switch (motion) {
    case Motion::Hold:
    case Motion::Cradle:
    case Motion::Lift:
    case Motion::Swing:
    case Motion::Toss:
    case Motion::Shake:
      if (motion == Motion::Cradle) {
        roll0 = (rng.chance(0.5) ? 1 : -1) * rng.normal(0.3, 0.3);
        pitch0 = rng.normal(0.15, 0.2);
      } else {
        roll0 = rng.normal(0, 0.3);
        pitch0 = rng.normal(0.25, 0.25);
      }
      break;
    default:
      break;
  }
}

// The gesture's own whole-body motion at one instant, added to the tilt and linear acceleration.
struct GestureMotion {
  Motion motion;
  double e, omega, phase0, duration, tempo;

  void add(double time, double& pitch, double& roll, double& lx, double& ly, double& lz,
           float& handsOn) const {
    switch (motion) {
      case Motion::Cradle:
        roll += 0.10 * e * std::sin(omega * time + phase0);
        break;
      case Motion::Rock:
        roll += 0.10 * e * std::sin(omega * time + phase0);
        pitch += 0.04 * e * std::sin(2 * omega * time);
        break;
      case Motion::Lift: {
        // Up at the start, down at the end: accelerate then decelerate over ~0.8 s.
        const double up = std::min(0.8, duration / 3), dn = duration - up - 0.2;
        if (time < up) lz += 0.35 * e * std::sin(2 * kPi * time / up);
        if (time > dn && time < dn + up) lz -= 0.35 * e * std::sin(2 * kPi * (time - dn) / up);
        break;
      }
      case Motion::Swing: {
        const double theta = 0.45 * e * std::sin(omega * time + phase0);
        const double thetaDot = 0.45 * e * omega * std::cos(omega * time + phase0);
        pitch += theta * 0.3;
        lz += 0.4 * thetaDot * thetaDot / 9.81 + (std::cos(theta) - 1);
        lx += 0.12 * e * std::sin(omega * time + phase0);
        break;
      }
      case Motion::Toss: {
        // Throw (hands accelerate it up), flight (free fall: the accelerometer reads ~0),
        // catch (a spike). Hands are off the body during the flight.
        const double period = 1.0 / tempo;
        const double c = std::fmod(time + phase0 / omega, period) / period;
        const double flight = std::min(0.45, 0.25 * e);
        if (c < 0.2)
          lz += 1.0 * e * std::sin(kPi * c / 0.2);
        else if (c < 0.2 + flight) {
          lz -= 1.0;
          handsOn = 0.0f;
        } else if (c < 0.2 + flight + 0.1)
          lz += 1.6 * e * std::sin(kPi * (c - 0.2 - flight) / 0.1);
        break;
      }
      case Motion::Shake:
        ly += 0.6 * e * std::sin(omega * time + phase0);
        break;
      default:
        break;
    }
  }
};

BodyMotion wholeBodyMotion(const Performance& perf, double dt, int64_t T, double duration,
                           Rng& rng) {
  const GestureSpec& g = *perf.gesture;
  BodyMotion m;
  m.handsOn.assign(T, 1.0f);
  m.ax.assign(T, 0.0f);
  m.ay.assign(T, 0.0f);
  m.az.assign(T, 0.0f);
  double pitch0 = rng.normal(0, 0.03), roll0 = rng.normal(0, 0.03);
  std::vector<float> tiltDrift(T);
  lowpassNoise(rng, 1.5, dt, tiltDrift);
  std::vector<float> sway(T);
  lowpassNoise(rng, 0.4, dt, sway);
  // The whole-body motion comes from the gesture, or from an incidental second action.
  const bool borrowed =
      g.motion == Motion::None && perf.secondary && perf.secondary->motion != Motion::None;
  const GestureSpec& mg = borrowed ? *perf.secondary : g;
  const double e = perf.energy * (borrowed ? 0.6 * perf.secondaryScale : 1.0);
  const double motionTempo = perf.tempo * mg.tempo / g.tempo;
  const double omega = 2 * kPi * motionTempo;
  const double phase0 = m.phase0 = rng.uniform(0, 2 * kPi);
  std::vector<float> fidget(T);
  lowpassNoise(rng, 0.25, dt, fidget);
  holdOrientation(mg.motion, rng, pitch0, roll0);
  pitch0 += perf.pitch;
  roll0 += perf.roll;
  const GestureMotion gestureMotion{mg.motion, e, omega, phase0, duration, motionTempo};
  for (int64_t t = 0; t < T; ++t) {
    const double time = double(t) * dt;
    double pitch = pitch0, roll = roll0;
    double lx = 0, ly = 0, lz = 0;  // linear acceleration, g, body frame
    const bool held = g.motion != Motion::None && g.motion != Motion::Push &&
                      g.motion != Motion::Pull && g.motion != Motion::Jerk &&
                      g.motion != Motion::Rock;
    if (held) {
      pitch += 0.08 * tiltDrift[t];
      lx += 0.015 * e * sway[t];
      lz += 0.015 * e * tiltDrift[t];
    } else {
      lz += 0.003 * std::sin(2 * kPi * 0.25 * time + phase0);  // the lap breathing
    }
    // Handling fidget: agitation moves the robot a little whatever the gesture.
    lx += perf.fidget * fidget[t];
    ly += perf.fidget * sway[t];
    lz += 0.5 * perf.fidget * tiltDrift[t];
    gestureMotion.add(time, pitch, roll, lx, ly, lz, m.handsOn[t]);
    // Gravity in the body frame, tilted by pitch (about y) and roll (about x).
    const double gx = -std::sin(pitch), gy = std::cos(pitch) * std::sin(roll),
                 gz = std::cos(pitch) * std::cos(roll);
    // During free fall gravity is not felt; lz = -1 above cancels gz approximately.
    m.ax[t] = float(gx + lx);
    m.ay[t] = float(gy + ly);
    m.az[t] = float(gz + lz);
  }
  return m;
}

// Contacts: where the hand(s) are and how hard they press, sample by sample.
std::vector<Contact> touchContacts(const Performance& perf, double phase0, double duration,
                                   double dt, int64_t T, const std::vector<float>& handsOn,
                                   Rng& rng) {
  const GestureSpec& g = *perf.gesture;
  std::vector<Contact> contacts;
  addContacts(g, perf.force, perf.tempo, perf.travel, perf.region, phase0, perf, duration, dt, T,
              handsOn, rng, contacts);
  if (perf.secondary) {
    // Incidental second action (stroking while holding, a pat between rubs): in proportion.
    const GestureSpec& g2 = *perf.secondary;
    const double rel = perf.secondaryScale;
    addContacts(g2, g2.force * perf.force / g.force * rel, g2.tempo * perf.tempo / g.tempo,
                g.travel > 0 ? g2.travel * perf.travel / g.travel : g2.travel, perf.secondaryRegion,
                phase0 + 1.7, perf, duration, dt, T, handsOn, rng, contacts);
  }
  return contacts;
}

// Touch shakes the frame: the fast part of each contact force pushes along its normal.
void addTouchShake(const std::vector<Contact>& contacts, const Performance& perf,
                   const SensorModel& sm, double dt, int64_t T, BodyMotion& m) {
  const GestureSpec& g = *perf.gesture;
  const double aVib = std::exp(-dt / 0.08), aSlow = std::exp(-dt / 0.5);
  for (const Contact& c : contacts) {
    double lpVib = 0, lpSlow = 0;
    for (int64_t t = 0; t < T; ++t) {
      const double f = c.f[t];
      lpVib = aVib * lpVib + (1 - aVib) * f;
      lpSlow = aSlow * lpSlow + (1 - aSlow) * f;
      const double v = sm.vibrationGain * (f - lpVib);
      m.ax[t] -= float(v * c.nx);
      m.ay[t] -= float(v * c.ny);
      m.az[t] -= float(v * c.nz);
      const double slide = 0.02 * (f - lpSlow);  // pushes and pulls slide the body
      const Motion motion = c.gesture->motion;
      if (motion == Motion::Push) m.ax[t] -= float(slide);
      if (motion == Motion::Pull) {
        m.ax[t] += float(1.5 * slide);
        m.az[t] += float(0.5 * slide);
      }
      if (motion == Motion::Jerk) m.ay[t] += float(0.3 * slide);
      if (c.gesture->pattern == Pattern::Vibrate)
        m.ay[t] += float(
            0.02 * perf.energy *
            std::sin(2 * kPi * c.gesture->tempo * perf.tempo / g.tempo * double(t) * dt + 1.3));
    }
  }
}

// The accelerometer's noisy, quantised reading of the motion.
void readAccelerometer(const BodyMotion& m, const SensorModel& sm, const SimulatorOptions& options,
                       int64_t T, Rng& rng, Trial& trial) {
  const auto& table = noiseTable();
  const double sdA = sm.accelNoise * options.noise;
  trial.accel.resize(T, 3);
  prefaultForWriting(trial.accel.data(), size_t(trial.accel.size()) * sizeof(float));
  float* out = trial.accel.data();
  for (int64_t t = 0; t < T; ++t) {
    const uint64_t r = rng.next();
    const float v[3] = {m.ax[t], m.ay[t], m.az[t]};
    for (int k = 0; k < 3; ++k) {
      const double noisy = v[k] + sdA * table[(r >> (12 * k)) & 4095];
      out[t * 3 + k] =
          float(std::clamp(std::round(noisy / sm.accelStep) * sm.accelStep, -2.0, 2.0));
    }
  }
}

// Sensor readings: force on each FSR through the fur, the FSR curve, 10-bit ADC.
void readPressure(const std::vector<Contact>& contacts, const Body& body, const SensorModel& sm,
                  const SimulatorOptions& options, int64_t T, Rng& rng, Trial& trial) {
  const int nSensors = int(body.sensors.size());
  const double pickup = sm.pickupRadius * options.sensorSize;
  std::vector<float> force(nSensors);
  std::vector<float> sx(nSensors), sy(nSensors);
  for (int i = 0; i < nSensors; ++i) {
    sx[i] = body.sensors[i].x;
    sy[i] = body.sensors[i].y;
  }
  Eigen::Map<Eigen::ArrayXf> forceA(force.data(), nSensors), sxA(sx.data(), nSensors),
      syA(sy.data(), nSensors);
  // Per sensor: resting reading, full-scale counts (gain x 1023) and whether it is alive.
  Eigen::ArrayXf offset(nSensors), fullScale(nSensors), alive(nSensors);
  for (int i = 0; i < nSensors; ++i) {
    offset[i] = body.sensors[i].offset;
    fullScale[i] = body.sensors[i].gain * 1023.0f;
    alive[i] = body.sensors[i].gain > 0 ? 1.0f : 0.0f;
  }
  trial.pressure.resize(T, nSensors);
  prefaultForWriting(trial.pressure.data(), size_t(trial.pressure.size()) * sizeof(float));
  float* out = trial.pressure.data();
  const auto& table = noiseTable();
  const float noiseSd = float(sm.noiseCounts * options.noise);
  const float thr = float(sm.threshold), half = float(sm.halfForce);
  std::vector<float> invR2(contacts.size()), share(contacts.size());
  for (size_t k = 0; k < contacts.size(); ++k) {
    const double r2 = contacts[k].radius * contacts[k].radius + pickup * pickup;
    invR2[k] = float(1 / r2);
    share[k] = float(std::min(1.0, 3 * pickup * pickup / r2));  // pressure x sensor area
  }
  Eigen::ArrayXf noise(nSensors);
  for (int64_t t = 0; t < T; ++t) {
    forceA.setZero();
    for (size_t k = 0; k < contacts.size(); ++k) {
      const Contact& c = contacts[k];
      const float f = c.f[t] * share[k];
      if (f <= 0) continue;
      // Compact-support kernel (1 - d^2/R^2)^2: no exp, and Eigen vectorises it.
      forceA += f * (1.0f - ((sxA - c.x[t]).square() + (syA - c.y[t]).square()) * invR2[k])
                        .max(0.0f)
                        .square();
    }
    // Each sensor's noise: 12 bits of a 64-bit random draw, five sensors to a draw.
    for (int i = 0; i < nSensors; i += 5) {
      uint64_t r = rng.next();
      for (int j = i; j < std::min(nSensors, i + 5); ++j, r >>= 12)
        noise[j] = table[r & 4095];
    }
    readSensors(force.data(), noise.data(), offset.data(), fullScale.data(), alive.data(), nSensors,
                noiseSd, thr, half, out + t * nSensors);
  }
}

}  // namespace

void synthesize(const Performance& perf, const Body& body, const SensorModel& sm,
                const SimulatorOptions& options, Rng& rng, Trial& trial) {
  const double fs = options.sampleRate;
  const double dt = 1.0 / fs;
  const int64_t T = std::max<int64_t>(2, std::llround(perf.duration * fs));
  const double duration = double(T) * dt;

  // Whole-body motion first: a toss takes the hands off the body while it flies.
  BodyMotion motion = wholeBodyMotion(perf, dt, T, duration, rng);
  const std::vector<Contact> contacts =
      touchContacts(perf, motion.phase0, duration, dt, T, motion.handsOn, rng);
  if (options.accelerometer) {
    addTouchShake(contacts, perf, sm, dt, T, motion);
    readAccelerometer(motion, sm, options, T, rng, trial);
  } else {
    trial.accel.resize(0, 3);
  }
  readPressure(contacts, body, sm, options, T, rng, trial);
}

}  // namespace ta::sim
