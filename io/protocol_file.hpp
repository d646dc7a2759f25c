#pragma once
// The protocol file (docs/recording.md): JSON, read with nlohmann-json and validated field by
// field; the paper's protocol is embedded as the default.
#include <string>

#include "core/recording/protocol.hpp"
#include "core/study.hpp"

namespace ta::io {

// Parses protocol JSON. `source` names the file in errors: InputError("FILE: field", expected).
Protocol parseProtocol(const std::string& json, const std::string& source);
// Reads and parses a protocol file (bounded read, regular files only).
Protocol loadProtocol(const std::string& path);
// The paper's protocol: the 9 emotions of the affect grid in random order, a survey of 30
// gestures on a 1..5 scale, each of the 26 recorded gestures rated 4 or 5 performed once.
const std::string& paperProtocolJson();
Protocol paperProtocol();
// The canonical JSON of a protocol (every field; parseProtocol(toJson(p)) == p). Stored in the
// study so a resumed recording checks it runs the same protocol.
std::string protocolToJson(const Protocol& protocol);

// The sensor layout a protocol's `sensors` describe: the simulated Haptic Creature body, a grid
// (r1c1..), or numbered channels (ch1..).
SensorLayout layoutFor(const ProtocolSensors& sensors);

}  // namespace ta::io
