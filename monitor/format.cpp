#include "monitor/format.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "nao.h"
#include "services/runtime/description.hpp"

namespace naostack::monitor {

std::string sanitize(const std::string& in, size_t max_bytes)
{
  std::string out;
  out.reserve(std::min(in.size(), max_bytes));
  const auto* s = reinterpret_cast<const unsigned char*>(in.data());
  const size_t n = in.size();
  size_t i = 0;
  while (i < n && out.size() < max_bytes) {
    const unsigned char c = s[i];
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
      ++i;
      continue;
    }
    // A well-formed UTF-8 sequence (no overlongs, no surrogates, <= U+10FFFF) is kept whole.
    size_t len = 0;
    uint32_t cp = 0;
    if (c >= 0xc2 && c <= 0xdf) {
      len = 2;
      cp = c & 0x1f;
    } else if (c >= 0xe0 && c <= 0xef) {
      len = 3;
      cp = c & 0x0f;
    } else if (c >= 0xf0 && c <= 0xf4) {
      len = 4;
      cp = c & 0x07;
    }
    bool ok = len > 0 && i + len <= n;
    for (size_t k = 1; ok && k < len; ++k) {
      if ((s[i + k] & 0xc0) != 0x80) ok = false;
      cp = (cp << 6) | (s[i + k] & 0x3f);
    }
    if (ok) {
      if ((len == 3 && (cp < 0x800 || (cp >= 0xd800 && cp <= 0xdfff))) || (len == 4 && (cp < 0x10000 || cp > 0x10ffff)))
        ok = false;
    }
    if (ok && out.size() + len <= max_bytes) {
      out.append(in, i, len);
      i += len;
    } else if (ok) {
      break;  // would exceed the limit: cut before the character, never inside it
    } else {
      out += '?';
      ++i;
    }
  }
  return out;
}

void json_string(std::string& out, const std::string& s)
{
  runtime::append_json_string(out, s, true);  // the page embeds it
}

void json_number(std::string& out, double v)
{
  if (!std::isfinite(v)) {
    out += "null";
    return;
  }
  char buf[32];
  if (v == std::floor(v) && std::fabs(v) < 1e15) {
    std::snprintf(buf, sizeof buf, "%.0f", v);
  } else {
    std::snprintf(buf, sizeof buf, "%.6g", v);
  }
  out += buf;
}

std::string base64(const uint8_t* data, size_t n)
{
  static const char* tbl = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((n + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < n; i += 3) {
    const uint32_t v = (data[i] << 16) | (data[i + 1] << 8) | data[i + 2];
    out += tbl[(v >> 18) & 63];
    out += tbl[(v >> 12) & 63];
    out += tbl[(v >> 6) & 63];
    out += tbl[v & 63];
  }
  if (i < n) {
    uint32_t v = data[i] << 16;
    if (i + 1 < n) v |= data[i + 1] << 8;
    out += tbl[(v >> 18) & 63];
    out += tbl[(v >> 12) & 63];
    out += i + 1 < n ? tbl[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

void thumbnail_rgb(uint16_t p, uint8_t rgb[3])
{
  // Y>>2 in bits 15..10, Cb>>3 in 9..5, Cr>>3 in 4..0 (paper §4.2); shifted back, so neutral
  // chroma (128) stays neutral grey.
  const double y = (p >> 10) << 2;
  const double cb = (((p >> 5) & 31) << 3) - 128.0;
  const double cr = ((p & 31) << 3) - 128.0;
  const double v[3] = {y + 1.402 * cr, y - 0.344136 * cb - 0.714136 * cr, y + 1.772 * cb};
  for (int i = 0; i < 3; ++i) rgb[i] = static_cast<uint8_t>(std::clamp(std::lround(v[i]), 0l, 255l));
}

std::string csv_field(const std::string& s)
{
  // A leading = + - @ would be a formula in a spreadsheet: quote and prefix with '.
  const bool formula = !s.empty() && (s[0] == '=' || s[0] == '+' || s[0] == '-' || s[0] == '@');
  if (s.find_first_of(",\"\n\r") == std::string::npos && !formula) return s;
  std::string out = "\"";
  if (formula) out += '\'';
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  out += '"';
  return out;
}

std::string process_state_name(uint8_t state)
{
  switch (state) {
    case nao::PROCESS_STOPPED:
      return "stopped";
    case nao::PROCESS_STARTING:
      return "starting";
    case nao::PROCESS_READY:
      return "ready";
    case nao::PROCESS_BACKOFF:
      return "backoff";
    case nao::PROCESS_FAILED:
      return "failed";
    case nao::PROCESS_MISSING:
      return "missing";
    default:
      return std::to_string(state);
  }
}

}  // namespace naostack::monitor
