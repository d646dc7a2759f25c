#include "app/record/prompt_messages.hpp"

#include <nlohmann/json.hpp>

namespace ta::app {

using nlohmann::json;

namespace {

json base(const char* type, const PromptContext& ctx, int step) {
  return {
      {"type", type}, {"participant", ctx.participant}, {"session", ctx.session}, {"step", step}};
}

json emotionJson(const ProtocolEmotion& e) {
  return {{"code", e.code}, {"name", e.name}, {"scenario", e.scenario}};
}

}  // namespace

std::string promptLine(const Protocol& protocol, const Prompt& prompt, const PromptContext& ctx) {
  json j = base(promptKindName(prompt.kind), ctx, prompt.step);
  switch (prompt.kind) {
    case Prompt::Kind::Instructions:
      j["protocol"] = protocol.name;
      j["text"] = protocol.instructions;
      break;
    case Prompt::Kind::Survey: {
      j["emotion"] = emotionJson(protocol.emotions[size_t(prompt.emotion)]);
      j["emotion_ordinal"] = prompt.emotionOrdinal;
      j["emotions"] = protocol.emotions.size();
      json gestures = json::array();
      for (const ProtocolGesture& g : protocol.gestures)
        gestures.push_back({{"name", g.name}, {"description", g.description}});
      j["gestures"] = gestures;
      j["scale"] = {{"min", protocol.scaleMin},
                    {"max", protocol.scaleMax},
                    {"low", protocol.scaleLowLabel},
                    {"high", protocol.scaleHighLabel}};
      break;
    }
    case Prompt::Kind::Perform: {
      j["emotion"] = emotionJson(protocol.emotions[size_t(prompt.emotion)]);
      j["emotion_ordinal"] = prompt.emotionOrdinal;
      if (prompt.gesture >= 0) {
        const ProtocolGesture& g = protocol.gestures[size_t(prompt.gesture)];
        j["gesture"] = {{"name", g.name}, {"description", g.description}};
      } else {
        j["gesture"] = nullptr;  // a free touch
      }
      j["repetition"] = prompt.repetition;
      j["attempt"] = ctx.attempt;
      j["trial"] = prompt.trialId;
      j["seconds"] = protocol.trialSeconds;
      break;
    }
    case Prompt::Kind::Done:
      break;
  }
  return j.dump();
}

std::string restLine(const PromptContext& ctx, int step, double seconds) {
  json j = base("rest", ctx, step);
  j["seconds"] = seconds;
  return j.dump();
}

std::optional<PromptAnswer> parseAnswer(const std::string& line, const Protocol& protocol,
                                        std::string& error) {
  json j;
  try {
    j = json::parse(line);
  } catch (const json::exception&) {
    error = "not JSON";
    return std::nullopt;
  }
  if (!j.is_object() || !j.contains("type") || !j["type"].is_string() || !j.contains("step") ||
      !j["step"].is_number_integer()) {
    error = "an object with type and step";
    return std::nullopt;
  }
  PromptAnswer a;
  a.step = j["step"].get<int>();
  a.session = j.value("session", "");
  const std::string type = j["type"].get<std::string>();
  if (type == "ack") return a;
  if (type != "answer" || !j.contains("ratings")) {
    error = "type ack, or answer with ratings";
    return std::nullopt;
  }
  a.kind = PromptAnswer::Kind::Answer;
  const json& r = j["ratings"];
  for (size_t g = 0; g < protocol.gestures.size(); ++g) {
    const json* v = nullptr;
    if (r.is_array() && g < r.size()) v = &r[g];
    if (r.is_object() && r.contains(protocol.gestures[g].name)) v = &r[protocol.gestures[g].name];
    if (!v || !v->is_number_integer()) {
      error = "a rating for " + protocol.gestures[g].name;
      return std::nullopt;
    }
    const int x = v->get<int>();
    if (x < protocol.scaleMin || x > protocol.scaleMax) {
      error = "ratings within " + std::to_string(protocol.scaleMin) + ".." +
              std::to_string(protocol.scaleMax);
      return std::nullopt;
    }
    a.ratings.push_back(x);
  }
  return a;
}

std::string answerLine(const PromptContext& ctx, int step, const Protocol& protocol,
                       const std::vector<int>& ratings) {
  json r = json::object();
  for (size_t g = 0; g < protocol.gestures.size() && g < ratings.size(); ++g)
    r[protocol.gestures[g].name] = ratings[g];
  json j = base("answer", ctx, step);
  j["ratings"] = r;
  return j.dump();
}

std::optional<ReceivedPrompt> parsePrompt(const std::string& line) {
  try {
    const json j = json::parse(line);
    ReceivedPrompt p;
    p.type = j.at("type").get<std::string>();
    p.participant = j.value("participant", "");
    p.session = j.value("session", "");
    p.step = j.value("step", -1);
    p.attempt = j.value("attempt", 1);
    p.repetition = j.value("repetition", 1);
    p.seconds = j.value("seconds", 0.0);
    if (j.contains("emotion") && j["emotion"].is_object())
      p.emotionCode = j["emotion"].value("code", "");
    if (j.contains("gesture") && j["gesture"].is_object())
      p.gesture = j["gesture"].value("name", "");
    return p;
  } catch (const nlohmann::json::exception&) {
    return std::nullopt;
  }
}

}  // namespace ta::app
