#pragma once
// The plainest frame a microcontroller can send (docs/recording.md#serial): one line of numbers,
// the pressure channels then `accelValues` accelerometer values, separated by spaces, commas,
// semicolons or tabs. The receiver numbers the frames and stamps them with their arrival time.
#include <string_view>

#include "core/live/stream_protocol.hpp"

namespace ta {

// Parses one line (without '\n') into frame.pressure / frame.accel; false (frame untouched) when a
// field is not a finite number or the line has no more than `accelValues` values.
bool parseValuesLine(std::string_view line, int accelValues, Frame& frame);

}  // namespace ta
