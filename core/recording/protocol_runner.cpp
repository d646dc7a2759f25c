#include "core/recording/protocol_runner.hpp"

#include <algorithm>
#include <numeric>
#include <stdexcept>

#include "core/random.hpp"

namespace ta {

const char* promptKindName(Prompt::Kind kind) {
  switch (kind) {
    case Prompt::Kind::Instructions:
      return "instructions";
    case Prompt::Kind::Survey:
      return "survey";
    case Prompt::Kind::Perform:
      return "perform";
    case Prompt::Kind::Done:
      break;
  }
  return "done";
}

ProtocolRunner::ProtocolRunner(Protocol protocol, std::string participantId)
    : protocol_(std::move(protocol)), participant_(std::move(participantId)) {
  emotionOrder_.resize(protocol_.emotions.size());
  std::iota(emotionOrder_.begin(), emotionOrder_.end(), 0);
  if (protocol_.shuffleEmotions) {
    Rng rng(deriveSeed(participantSeed(protocol_, participant_), 0));
    rng.shuffle(emotionOrder_.begin(), emotionOrder_.end());
  }
  current_.kind = Prompt::Kind::Instructions;
  current_.step = 0;
}

void ProtocolRunner::acknowledgeInstructions() {
  if (current_.kind != Prompt::Kind::Instructions) return;
  step_ = 1;
  enterEmotion(0);
}

void ProtocolRunner::enterEmotion(int ordinal) {
  ordinal_ = ordinal;
  performances_.clear();
  performance_ = 0;
  if (ordinal_ >= int(emotionOrder_.size())) {
    current_ = Prompt{};
    current_.kind = Prompt::Kind::Done;
    current_.step = step_;
    return;
  }
  if (protocol_.survey) {
    current_ = Prompt{};
    current_.kind = Prompt::Kind::Survey;
    current_.step = step_;
    current_.emotion = emotionOrder_[size_t(ordinal_)];
    current_.emotionOrdinal = ordinal_ + 1;
    return;
  }
  planPerformances({});
  nextPerformanceOrEmotion();
}

void ProtocolRunner::answerSurvey(const std::vector<int>& ratings) {
  if (current_.kind != Prompt::Kind::Survey)
    throw std::invalid_argument("a survey answer while the prompt is not a survey");
  if (ratings.size() != protocol_.gestures.size())
    throw std::invalid_argument("a survey answer needs " +
                                std::to_string(protocol_.gestures.size()) + " ratings, got " +
                                std::to_string(ratings.size()));
  for (int r : ratings)
    if (r < protocol_.scaleMin || r > protocol_.scaleMax)
      throw std::invalid_argument("a rating " + std::to_string(r) + " outside the scale " +
                                  std::to_string(protocol_.scaleMin) + ".." +
                                  std::to_string(protocol_.scaleMax));
  ++step_;
  planPerformances(ratings);
  nextPerformanceOrEmotion();
}

std::string ProtocolRunner::trialIdFor(int emotion, int gesture, int repetition) const {
  const std::string what = gesture >= 0 ? protocol_.gestures[size_t(gesture)].name : "FREE";
  std::string id = participant_ + "-" + protocol_.emotions[size_t(emotion)].code + "-" + what;
  if (protocol_.repetitions > 1 || gesture < 0) id += "-" + std::to_string(repetition);
  for (char& c : id)
    if (c == ' ') c = '_';
  return id;
}

void ProtocolRunner::planPerformances(const std::vector<int>& ratings) {
  const int emotion = emotionOrder_[size_t(ordinal_)];
  std::vector<int> chosen;  // indices into protocol_.gestures, or -1 for a free touch
  switch (protocol_.rule) {
    case PerformRule::Threshold:
      for (size_t g = 0; g < protocol_.gestures.size(); ++g)
        if (protocol_.gestures[g].performed && ratings[g] >= protocol_.threshold)
          chosen.push_back(int(g));
      break;
    case PerformRule::List:
      for (const std::string& name : protocol_.performList)
        for (size_t g = 0; g < protocol_.gestures.size(); ++g)
          if (protocol_.gestures[g].name == name) chosen.push_back(int(g));
      break;
    case PerformRule::FreeTouch:
      chosen.push_back(-1);
      break;
  }
  if (protocol_.shuffleGestures) {
    Rng rng(deriveSeed(participantSeed(protocol_, participant_), uint64_t(emotion) + 1));
    rng.shuffle(chosen.begin(), chosen.end());
  }
  for (int rep = 1; rep <= protocol_.repetitions; ++rep)
    for (int g : chosen) {
      Prompt p;
      p.kind = Prompt::Kind::Perform;
      p.emotion = emotion;
      p.gesture = g;
      p.repetition = rep;
      p.emotionOrdinal = ordinal_ + 1;
      p.trialId = trialIdFor(emotion, g, rep);
      performances_.push_back(p);
    }
}

void ProtocolRunner::nextPerformanceOrEmotion() {
  if (performance_ < performances_.size()) {
    current_ = performances_[performance_];
    current_.step = step_;
    return;
  }
  enterEmotion(ordinal_ + 1);
}

void ProtocolRunner::completeTrial(bool recorded) {
  if (current_.kind != Prompt::Kind::Perform || !recorded) return;
  ++performed_;
  ++performance_;
  ++step_;
  nextPerformanceOrEmotion();
}

void ProtocolRunner::restore(const std::vector<std::vector<int>>& surveyAnswers,
                             const std::vector<std::string>& recordedTrialIds) {
  const auto recorded = [&](const std::string& id) {
    return std::find(recordedTrialIds.begin(), recordedTrialIds.end(), id) !=
           recordedTrialIds.end();
  };
  const auto answered = [&](int e) {
    return size_t(e) < surveyAnswers.size() && !surveyAnswers[size_t(e)].empty();
  };
  // Anything recorded means the instructions were read.
  bool any = !recordedTrialIds.empty();
  for (int e = 0; e < int(protocol_.emotions.size()); ++e)
    any = any || answered(e);
  if (!any) return;
  acknowledgeInstructions();
  while (!done()) {
    if (current_.kind == Prompt::Kind::Survey) {
      if (!answered(current_.emotion)) return;
      answerSurvey(surveyAnswers[size_t(current_.emotion)]);
    } else if (current_.kind == Prompt::Kind::Perform) {
      if (!recorded(current_.trialId)) return;
      completeTrial(true);
    } else {
      return;
    }
  }
}

}  // namespace ta
