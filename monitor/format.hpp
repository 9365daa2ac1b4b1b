// Formatting the monitor's output: text from the network made safe to show, JSON, base64, CSV,
// thumbnail pixels and launcher state names. Plain C++, no state.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace naostack::monitor {

// Text that came over the network, made safe to show: valid UTF-8 kept, every invalid byte and
// control character replaced by '?', at most max_bytes long.
std::string sanitize(const std::string& in, size_t max_bytes = 64);
// Appends s as a JSON string literal ("<" escaped too, so it can never close a script tag).
void json_string(std::string& out, const std::string& s);
// Appends a number; NaN and infinities become null (JSON has no NaN).
void json_number(std::string& out, double v);
std::string base64(const uint8_t* data, size_t n);
// 6/5/5 packed YCbCr thumbnail pixel (DESIGN.md §6 logging) to RGB.
void thumbnail_rgb(uint16_t packed, uint8_t rgb[3]);
// One CSV field, quoted when it must be.
std::string csv_field(const std::string& s);
// Name of a launcher process state (nao::PROCESS_*), or its number for one we do not know.
std::string process_state_name(uint8_t state);

}  // namespace naostack::monitor
