// The simulated study: participants, their survey, the recording protocol, and the parallel,
// thread-count-independent generation of every trial.
#include "core/simulator/simulator.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <exception>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "core/error.hpp"
#include "core/simulator/model.hpp"
#include "core/thread_pool.hpp"

namespace ta {
namespace {

// The digital twin's model (core/simulator/model.hpp).
using sim::Body;
using sim::Calibration;
using sim::GestureSpec;
using sim::gestureSpecs;
using sim::kParticipantStream;
using sim::kProtocolStream;
using sim::kRegionCount;
using sim::kSurveyStream;
using sim::kTrialStream;
using sim::makeBody;
using sim::Performance;
using sim::Region;
using sim::SensorModel;

// docs/method.md#study: recorded instances per emotion e1..e9 over 31 participants.
constexpr double kPaperEmotionCounts[9] = {223, 308, 337, 210, 275, 353, 237, 233, 298};
constexpr int kPaperParticipants = 31;

// Survey rating noise (1..5 scale): a person's general tendency to rate high, their liking of a
// gesture whatever they feel, and the cell's own noise.
constexpr double kRaterBiasSd = 0.4, kGesturePrefSd = 0.6, kCellSd = 0.7;

// How distinctly each valence is expressed in the touch (the paper: negative emotions hardest).
double valenceDistinctness(int valence, double negativeKnob, const Calibration& c) {
  return valence < 0 ? c.negativeDistinct * negativeKnob : valence == 0 ? c.neutralDistinct : 1.0;
}

struct Block {  // one person feeling one emotion: their own way of expressing it
  double force = 0, tempo = 0, energy = 0, pitch = 0, roll = 0;  // log-factors, radians
  std::array<double, kRegionCount> region{};                     // region preference factor
};

struct Participant {
  double forceScale = 1, tempoScale = 1, energyScale = 1, handScale = 1;
  double expressiveness = 1, irregularity = 1;
  double raterBias = 0;
  std::vector<double> gesturePref;                  // survey, per survey gesture
  std::array<double, kRegionCount> regionPref{};    // where this person likes to touch
  std::vector<Block> blocks;                        // per emotion
  std::vector<std::array<double, 2>> gestureStyle;  // personal force/tempo per survey gesture
};

Participant makeParticipant(const SimulatorOptions& o, const Calibration& c, int p, int emotions,
                            int gestures) {
  sim::Rng rng(sim::deriveSeed(o.seed, kParticipantStream, uint64_t(p)));
  const double v = o.participantVariability;
  Participant q;
  q.forceScale = rng.lognormalFactor(c.personForceSd * v);
  q.tempoScale = rng.lognormalFactor(c.personTempoSd * v);
  q.energyScale = rng.lognormalFactor(c.personEnergySd * v);
  q.handScale = rng.lognormalFactor(c.personHandSd * v);
  q.expressiveness = rng.lognormalFactor(c.expressivenessSd * v);
  q.irregularity = rng.lognormalFactor(c.irregularitySd * v);
  q.raterBias = rng.normal(0, kRaterBiasSd * v);
  q.gesturePref.resize(gestures);
  for (double& x : q.gesturePref)
    x = rng.normal(0, kGesturePrefSd * v);
  for (double& x : q.regionPref)
    x = rng.lognormalFactor(c.regionSd * v);
  q.blocks.resize(emotions);
  for (Block& b : q.blocks) {
    b.force = rng.normal(0, c.blockForceSd * v);
    b.tempo = rng.normal(0, c.blockTempoSd * v);
    b.energy = rng.normal(0, c.blockEnergySd * v);
    b.pitch = rng.normal(0, c.blockTiltSd * v);
    b.roll = rng.normal(0, c.blockTiltSd * v);
    for (double& x : b.region)
      x = rng.normal(0, c.blockRegionSd * v);
  }
  q.gestureStyle.resize(gestures);
  for (auto& s : q.gestureStyle)
    for (double& x : s)
      x = rng.normal(0, c.gestureStyleSd * v);
  return q;
}

double normalCdf(double z) {
  return 0.5 * std::erfc(-z / std::sqrt(2.0));
}

// Survey means mu(e, g) = popularity + choice * (affinities) + offset(e); the offsets are solved
// so the expected number of gestures rated 4-5 per person matches the paper's per-emotion counts.
std::vector<std::vector<double>> surveyMeans(const SimulatorOptions& o,
                                             const std::vector<Emotion>& emotions) {
  const auto& specs = gestureSpecs();
  const double v = o.participantVariability;
  const double sd = std::sqrt(std::pow(kRaterBiasSd * v, 2) + std::pow(kGesturePrefSd * v, 2) +
                              kCellSd * kCellSd);
  std::vector<std::vector<double>> mu(emotions.size(), std::vector<double>(specs.size()));
  for (size_t e = 0; e < emotions.size(); ++e) {
    const double val = emotions[e].valence, aro = emotions[e].arousal;
    std::vector<double> base(specs.size());
    for (size_t g = 0; g < specs.size(); ++g) {
      const GestureSpec& s = specs[g];
      const double comfort = (val < 0 && aro <= 0) ? s.comfort : 0.0;
      base[g] = s.popularity + o.gestureChoiceStrength *
                                   (val * s.valenceAffinity + aro * s.arousalAffinity + comfort);
    }
    const double target = kPaperEmotionCounts[e] / kPaperParticipants;  // per person
    double lo = -6, hi = 6;
    for (int it = 0; it < 60; ++it) {
      const double mid = 0.5 * (lo + hi);
      double expected = 0;
      for (size_t g = 0; g < specs.size(); ++g)
        expected += normalCdf((base[g] + mid - 3.5) / sd);
      (expected < target ? lo : hi) = mid;
    }
    for (size_t g = 0; g < specs.size(); ++g)
      mu[e][g] = base[g] + 0.5 * (lo + hi);
  }
  return mu;
}

struct PlannedTrial {
  int participant, emotion, surveyGesture, studyGesture, repetition;
};

void checkOptions(const SimulatorOptions& o) {
  auto bad = [](const std::string& what) { throw std::invalid_argument("simulator: " + what); };
  if (o.participants < 1 || o.participants > 10000) bad("participants must be in 1..10000");
  if (!(o.scale >= 0) || o.scale > 100) bad("scale must be in 0..100");
  if (!(o.sampleRate >= 5) || o.sampleRate > 2000) bad("sampleRate must be in 5..2000 Hz");
  if (!(o.affectStrength >= 0) || o.affectStrength > 10) bad("affectStrength must be in 0..10");
  if (!(o.gestureChoiceStrength >= 0) || o.gestureChoiceStrength > 10)
    bad("gestureChoiceStrength must be in 0..10");
  if (!(o.sensorSize > 0) || o.sensorSize > 10) bad("sensorSize must be in (0, 10]");
  if (!(o.noise >= 0) || o.noise > 100) bad("noise must be in 0..100");
  if (o.deadSensors < 0 || o.weakSensors < 0) bad("dead/weak sensor counts must be >= 0");
  if (!(o.participantVariability >= 0) || o.participantVariability > 10)
    bad("participantVariability must be in 0..10");
  if (!(o.trialVariability >= 0) || o.trialVariability > 10)
    bad("trialVariability must be in 0..10");
  if (!(o.negativeDistinctness >= 0) || o.negativeDistinctness > 10)
    bad("negativeDistinctness must be in 0..10");
  if (!(o.meanDuration > 0) || !(o.sdDuration >= 0) || !(o.minDuration > 0) ||
      o.meanDuration > 600 || o.minDuration > o.meanDuration)
    bad("durations must satisfy 0 < minDuration <= meanDuration <= 600 s, sd >= 0");
}

std::string pad(int value, int width) {
  std::string s = std::to_string(value);
  return std::string(std::max(0, width - int(s.size())), '0') + s;
}

}  // namespace

std::string describeOptions(const SimulatorOptions& o) {
  std::ostringstream s;
  s << "seed=" << o.seed << " participants=" << o.participants << " scale=" << o.scale
    << " sampleRate=" << o.sampleRate << " affectStrength=" << o.affectStrength
    << " gestureChoiceStrength=" << o.gestureChoiceStrength << " sensorCount=" << o.sensorCount
    << " sensorSize=" << o.sensorSize << " noise=" << o.noise << " deadSensors=" << o.deadSensors
    << " weakSensors=" << o.weakSensors << " participantVariability=" << o.participantVariability
    << " trialVariability=" << o.trialVariability
    << " negativeDistinctness=" << o.negativeDistinctness
    << " accelerometer=" << (o.accelerometer ? "on" : "off") << " meanDuration=" << o.meanDuration
    << " sdDuration=" << o.sdDuration << " minDuration=" << o.minDuration;
  return s.str();
}

SensorLayout simulatedLayout(const SimulatorOptions& options) {
  checkOptions(options);
  return makeBody(options).layout;
}

Study simulateStudy(const SimulatorOptions& o, Progress* progress) {
  return sim::simulateStudyWith(o, sim::Calibration{}, progress);
}

namespace {

std::vector<Participant> makePeople(const SimulatorOptions& o, const Calibration& c, int E, int G) {
  std::vector<Participant> people;
  for (int p = 0; p < o.participants; ++p)
    people.push_back(makeParticipant(o, c, p, E, G));
  // Centre the survey tendencies over the sample, so that the study's size does not swing by
  // hundreds of trials with the seed (one generous rater shifts the whole count otherwise).
  if (o.participants > 1) {
    double bias = 0;
    for (const Participant& q : people)
      bias += q.raterBias / o.participants;
    for (Participant& q : people)
      q.raterBias -= bias;
    for (int g = 0; g < G; ++g) {
      double pref = 0;
      for (const Participant& q : people)
        pref += q.gesturePref[g] / o.participants;
      for (Participant& q : people)
        q.gesturePref[g] -= pref;
    }
  }
  return people;
}

// The survey: 30 gestures x 9 emotions rated 1..5 by everyone.
void rateSurvey(const SimulatorOptions& o, const std::vector<Participant>& people,
                const std::vector<int>& specOf, const std::vector<std::string>& surveyNames,
                Study& study) {
  const int E = int(study.emotions.size()), G = int(surveyNames.size());
  const auto mu = surveyMeans(o, study.emotions);
  study.survey.resize(o.participants, E, surveyNames);
  for (int p = 0; p < o.participants; ++p) {
    sim::Rng rng(sim::deriveSeed(o.seed, kSurveyStream, uint64_t(p)));
    for (int e = 0; e < E; ++e)
      for (int g = 0; g < G; ++g) {
        const double x = mu[e][specOf[g]] + people[p].raterBias + people[p].gesturePref[g] +
                         rng.normal(0, kCellSd);
        study.survey.rating(p, e, g) = uint8_t(std::clamp<long>(std::lround(x), 1, 5));
      }
  }
}

// Drop the 4 least-performed gestures (ties: the later in the survey order goes); the kept ones
// are the study's gestures. Returns each survey gesture's study index, -1 if dropped.
std::vector<int> keepMostPerformed(const SimulatorOptions& o,
                                   const std::vector<std::string>& surveyNames, Study& study) {
  const int E = int(study.emotions.size()), G = int(surveyNames.size());
  std::vector<int> performed(G, 0);
  for (int p = 0; p < o.participants; ++p)
    for (int e = 0; e < E; ++e)
      for (int g = 0; g < G; ++g)
        performed[g] += study.survey.rating(p, e, g) >= 4;
  std::vector<int> order(G);
  for (int g = 0; g < G; ++g)
    order[g] = g;
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return performed[a] != performed[b] ? performed[a] < performed[b] : a > b;
  });
  const int dropCount = std::max(0, G - 26);
  std::vector<bool> kept(G, true);
  for (int k = 0; k < dropCount; ++k)
    kept[order[k]] = false;
  std::vector<int> studyIndex(G, -1);
  for (int g = 0; g < G; ++g)
    if (kept[g]) {
      studyIndex[g] = int(study.gestures.size());
      study.gestures.push_back(surveyNames[g]);
    }
  return studyIndex;
}

// The protocol: each person feels the emotions in a random order and performs every kept
// gesture they rated 4-5, in a random order (scale repeats or thins the recordings).
// `chosenFor[p * E + e]`: the survey gestures person p performs feeling emotion e.
std::vector<PlannedTrial> planProtocol(const SimulatorOptions& o, const Study& study,
                                       const std::vector<int>& studyIndex,
                                       std::vector<std::vector<int>>& chosenFor) {
  const int E = int(study.emotions.size()), G = int(studyIndex.size());
  std::vector<PlannedTrial> plan;
  chosenFor.assign(size_t(o.participants) * E, {});
  for (int p = 0; p < o.participants; ++p) {
    sim::Rng rng(sim::deriveSeed(o.seed, kProtocolStream, uint64_t(p)));
    std::vector<int> emotionOrder(E);
    for (int e = 0; e < E; ++e)
      emotionOrder[e] = e;
    for (int i = E - 1; i > 0; --i)
      std::swap(emotionOrder[i], emotionOrder[rng.below(i + 1)]);
    for (int e : emotionOrder) {
      std::vector<int> chosen;
      for (int g = 0; g < G; ++g)
        if (studyIndex[g] >= 0 && study.survey.rating(p, e, g) >= 4) chosen.push_back(g);
      chosenFor[size_t(p) * E + e] = chosen;
      for (int i = int(chosen.size()) - 1; i > 0; --i)
        std::swap(chosen[i], chosen[rng.below(i + 1)]);
      for (int g : chosen) {
        const int reps =
            int(std::floor(o.scale)) + (rng.chance(o.scale - std::floor(o.scale)) ? 1 : 0);
        for (int r = 0; r < reps; ++r)
          plan.push_back({p, e, g, studyIndex[g], r});
      }
    }
  }
  return plan;
}

// One planned trial made: how the person performs the gesture feeling the emotion, then the
// sensors' recording of it. Each trial from its own stream of (seed, participant, emotion,
// gesture, repetition), so the result is independent of the thread count and of the order.
struct TrialMaker {
  const SimulatorOptions& o;
  const Calibration& c;
  const Body& body;
  const SensorModel& sensorModel;
  const std::vector<GestureSpec>& specs;
  const std::vector<int>& specOf;
  const std::vector<Participant>& people;
  const std::vector<std::vector<int>>& chosenFor;
  const std::vector<PlannedTrial>& plan;
  Study& study;
  double logSd = 0, logMean = 0;

  void make(size_t i) const {
    const PlannedTrial& pt = plan[i];
    const Emotion& em = study.emotions[pt.emotion];
    const GestureSpec& g = specs[specOf[pt.surveyGesture]];
    sim::Rng rng(sim::deriveSeed(
        o.seed, kTrialStream, uint64_t(pt.participant),
        (uint64_t(pt.emotion) * 64 + uint64_t(pt.surveyGesture)) * 4096 + uint64_t(pt.repetition)));
    const Performance perf = perform(pt, g, em, rng);
    Trial& t = study.trials[i];
    t.id = study.participants[pt.participant] + "-" + em.code + "-" + g.name + "-" +
           std::to_string(pt.repetition + 1);
    std::replace(t.id.begin(), t.id.end(), ' ', '_');
    t.participant = pt.participant;
    t.emotion = pt.emotion;
    t.gesture = pt.studyGesture;
    t.sampleRate = o.sampleRate;
    synthesize(perf, body, sensorModel, o, rng, t);
  }

  Performance perform(const PlannedTrial& pt, const GestureSpec& g, const Emotion& em,
                      sim::Rng& rng) const {
    const int E = int(study.emotions.size());
    const Participant& q = people[pt.participant];
    Performance perf;
    perf.gesture = &g;
    perf.duration = std::max(o.minDuration, std::exp(logMean + logSd * rng.normal()));
    // Emotion: arousal raises force, tempo and energy; negative valence presses a little harder
    // and roughens the touch; positive valence smooths and regularises it. On top, the person's
    // own way of expressing this emotion (the block), all scaled by affectStrength.
    const double as = o.affectStrength;
    const double k =
        as * q.expressiveness * valenceDistinctness(em.valence, o.negativeDistinctness, c);
    const double a = em.arousal, v = em.valence;
    const Block& b = q.blocks[pt.emotion];
    const auto& gs = q.gestureStyle[pt.surveyGesture];
    const double tv = o.trialVariability;
    perf.force = g.force * q.forceScale *
                 std::exp(k * (c.arousalForce * a - c.valenceForce * v) + as * b.force + gs[0]) *
                 rng.lognormalFactor(c.trialForceSd * tv);
    perf.tempo = g.tempo * q.tempoScale * std::exp(k * c.arousalTempo * a + as * b.tempo + gs[1]) *
                 rng.lognormalFactor(c.trialTempoSd * tv);
    perf.energy = q.energyScale * std::exp(k * c.arousalEnergy * a + as * b.energy) *
                  rng.lognormalFactor(c.trialEnergySd * tv);
    perf.travel = g.travel * std::exp(k * c.arousalTravel * a) * rng.lognormalFactor(0.15 * tv);
    perf.jitter = g.irregular * q.irregularity * std::exp(-k * c.valenceJitter * v) *
                  rng.lognormalFactor(0.2 * tv);
    perf.tremor = 0.05 * std::exp(k * (-c.valenceTremor * v + c.arousalTremor * a));
    perf.handScale = q.handScale;
    perf.pitch = as * b.pitch + rng.normal(0, c.trialTiltSd * tv);
    perf.roll = as * b.roll + rng.normal(0, c.trialTiltSd * tv);
    // Where: the gesture's regions weighted by the person's liking (and this block's).
    auto pickRegion = [&](const GestureSpec& gesture) {
      double total = 0;
      std::array<double, kRegionCount> w{};
      for (int r = 0; r < kRegionCount; ++r)
        total += (w[r] = gesture.regions[r] * q.regionPref[r] * std::exp(as * b.region[r]));
      double pick = rng.uniform() * total;
      int region = 0;
      for (int r = 0; r < kRegionCount; ++r) {
        if (w[r] <= 0) continue;
        region = r;
        if ((pick -= w[r]) < 0) break;
      }
      return Region(region);
    };
    perf.region = pickRegion(g);
    perf.fidget = c.fidgetBase * std::exp(k * c.arousalFidget * a);
    // An incidental second action, from what this person does when feeling this emotion.
    if (rng.chance(c.mixChance)) {
      const auto& pool = chosenFor[size_t(pt.participant) * E + pt.emotion];
      std::vector<int> others;
      for (int x : pool)
        if (x != pt.surveyGesture) others.push_back(x);
      if (!others.empty()) {
        perf.secondary = &specs[specOf[others[rng.below(int(others.size()))]]];
        perf.secondaryScale = rng.uniform(c.mixScaleLo, c.mixScaleHi);
        perf.secondaryRegion = pickRegion(*perf.secondary);
      }
    }
    return perf;
  }
};

// Runs make(0..count-1) on up to `threads` threads taking the next index in turn; the first
// failure (or a cancel) stops every thread and is rethrown.
template <class Make>
void makeAll(size_t count, int threads, Progress* progress, const Make& make) {
  std::atomic<size_t> next{0};
  std::atomic<bool> stop{false};
  std::exception_ptr failure;
  std::mutex failureMutex;
  auto worker = [&] {
    try {
      for (;;) {
        if (stop.load(std::memory_order_relaxed)) return;
        if (progress && progress->cancelled()) throw Cancelled();
        const size_t i = next.fetch_add(1);
        if (i >= count) return;
        make(i);
        if (progress) progress->advance();
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(failureMutex);
      if (!failure) failure = std::current_exception();
      stop = true;
    }
  };
  if (threads == 1) {
    worker();
  } else {
    std::vector<std::thread> pool;
    for (int i = 0; i < threads; ++i)
      pool.emplace_back(worker);
    for (auto& th : pool)
      th.join();
  }
  if (failure) std::rethrow_exception(failure);
}

}  // namespace

Study sim::simulateStudyWith(const SimulatorOptions& o, const Calibration& c, Progress* progress) {
  checkOptions(o);
  const Body body = makeBody(o);
  const SensorModel sensorModel;
  const auto& specs = gestureSpecs();
  const std::vector<std::string>& surveyNames = surveyGestures();
  for (const std::string& n : surveyNames)
    gestureSpec(n);  // every surveyed gesture is modelled
  const int G = int(surveyNames.size());

  Study study;
  study.name = "simulated (seed " + std::to_string(o.seed) + ")";
  study.description =
      "Simulated Haptic Creature study (TouchAffect digital twin of Altun & MacLean 2015, "
      "docs/simulator.md): " +
      describeOptions(o);
  study.layout = body.layout;
  study.emotions = affectGridEmotions();
  study.emotionsOnAffectGrid = true;
  study.nominalSampleRate = o.sampleRate;
  const int E = int(study.emotions.size());
  const int width = o.participants > 99 ? (o.participants > 999 ? 4 : 3) : 2;
  for (int p = 0; p < o.participants; ++p)
    study.participants.push_back("P" + pad(p + 1, width));

  const std::vector<Participant> people = makePeople(o, c, E, G);
  // specs are in surveyGestures() order; map by name to be safe.
  std::vector<int> specOf(G);
  for (int g = 0; g < G; ++g)
    specOf[g] = int(&gestureSpec(surveyNames[g]) - specs.data());
  rateSurvey(o, people, specOf, surveyNames, study);
  const std::vector<int> studyIndex = keepMostPerformed(o, surveyNames, study);
  std::vector<std::vector<int>> chosenFor;
  const std::vector<PlannedTrial> plan = planProtocol(o, study, studyIndex, chosenFor);

  // The trials, in parallel.
  study.trials.resize(plan.size());
  if (progress) progress->addTotal(int64_t(plan.size()));
  TrialMaker maker{o, c, body, sensorModel, specs, specOf, people, chosenFor, plan, study};
  maker.logSd = std::sqrt(std::log(1 + std::pow(o.sdDuration / o.meanDuration, 2)));
  maker.logMean = std::log(o.meanDuration) - 0.5 * maker.logSd * maker.logSd;
  const int threads =
      std::max(1, std::min<int>(ThreadPool::resolveThreads(o.threads), int(plan.size())));
  makeAll(plan.size(), threads, progress, [&](size_t i) { maker.make(i); });
  return study;
}

}  // namespace ta
