// A small strict JSON parser for tests: the monitor's output must be valid JSON whatever robots
// send (NaN, garbage strings), and tests look values up in it.
#pragma once

#include <cctype>
#include <cstdlib>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace naostack::testing {

struct Json {
  enum Kind { Null, Bool, Number, String, Array, Object } kind = Null;
  bool b = false;
  double num = 0;
  std::string str;
  std::vector<Json> arr;
  std::map<std::string, Json> obj;

  const Json& operator[](const std::string& k) const
  {
    static const Json null;
    if (kind != Object) return null;
    auto it = obj.find(k);
    return it == obj.end() ? null : it->second;
  }
  const Json& operator[](size_t i) const
  {
    static const Json null;
    return kind == Array && i < arr.size() ? arr[i] : null;
  }
  bool is_null() const { return kind == Null; }

  static Json parse(const std::string& text)
  {
    size_t i = 0;
    Json j = value(text, i);
    ws(text, i);
    if (i != text.size()) throw std::runtime_error("json: trailing text at " + std::to_string(i));
    return j;
  }

private:
  static void ws(const std::string& s, size_t& i)
  {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\n' || s[i] == '\r' || s[i] == '\t')) ++i;
  }
  static void expect(const std::string& s, size_t& i, const char* lit)
  {
    for (const char* p = lit; *p; ++p, ++i) {
      if (i >= s.size() || s[i] != *p) throw std::runtime_error(std::string("json: expected ") + lit);
    }
  }
  static std::string string(const std::string& s, size_t& i)
  {
    expect(s, i, "\"");
    std::string out;
    while (true) {
      if (i >= s.size()) throw std::runtime_error("json: unterminated string");
      const unsigned char c = static_cast<unsigned char>(s[i++]);
      if (c == '"') return out;
      if (c < 0x20) throw std::runtime_error("json: raw control character in a string");
      if (c != '\\') {
        out += static_cast<char>(c);
        continue;
      }
      if (i >= s.size()) throw std::runtime_error("json: bad escape");
      const char e = s[i++];
      switch (e) {
        case '"':
          out += '"';
          break;
        case '\\':
          out += '\\';
          break;
        case '/':
          out += '/';
          break;
        case 'b':
          out += '\b';
          break;
        case 'f':
          out += '\f';
          break;
        case 'n':
          out += '\n';
          break;
        case 'r':
          out += '\r';
          break;
        case 't':
          out += '\t';
          break;
        case 'u': {
          if (i + 4 > s.size()) throw std::runtime_error("json: bad \\u");
          const unsigned cp = static_cast<unsigned>(std::stoul(s.substr(i, 4), nullptr, 16));
          i += 4;
          if (cp < 0x80)
            out += static_cast<char>(cp);
          else if (cp < 0x800) {
            out += static_cast<char>(0xc0 | (cp >> 6));
            out += static_cast<char>(0x80 | (cp & 63));
          } else {
            out += static_cast<char>(0xe0 | (cp >> 12));
            out += static_cast<char>(0x80 | ((cp >> 6) & 63));
            out += static_cast<char>(0x80 | (cp & 63));
          }
          break;
        }
        default:
          throw std::runtime_error("json: bad escape");
      }
    }
  }
  static Json value(const std::string& s, size_t& i)
  {
    ws(s, i);
    if (i >= s.size()) throw std::runtime_error("json: unexpected end");
    Json j;
    const char c = s[i];
    if (c == '{') {
      j.kind = Object;
      ++i;
      ws(s, i);
      if (i < s.size() && s[i] == '}') {
        ++i;
        return j;
      }
      while (true) {
        ws(s, i);
        std::string k = string(s, i);
        ws(s, i);
        expect(s, i, ":");
        j.obj[k] = value(s, i);
        ws(s, i);
        if (i < s.size() && s[i] == ',') {
          ++i;
          continue;
        }
        expect(s, i, "}");
        return j;
      }
    }
    if (c == '[') {
      j.kind = Array;
      ++i;
      ws(s, i);
      if (i < s.size() && s[i] == ']') {
        ++i;
        return j;
      }
      while (true) {
        j.arr.push_back(value(s, i));
        ws(s, i);
        if (i < s.size() && s[i] == ',') {
          ++i;
          continue;
        }
        expect(s, i, "]");
        return j;
      }
    }
    if (c == '"') {
      j.kind = String;
      j.str = string(s, i);
      return j;
    }
    if (c == 't') {
      expect(s, i, "true");
      j.kind = Bool;
      j.b = true;
      return j;
    }
    if (c == 'f') {
      expect(s, i, "false");
      j.kind = Bool;
      return j;
    }
    if (c == 'n') {
      expect(s, i, "null");
      return j;
    }
    const char* b = s.c_str() + i;
    char* e = nullptr;
    j.num = std::strtod(b, &e);
    if (e == b) throw std::runtime_error("json: bad value at " + std::to_string(i));
    // strtod accepts nan/inf; JSON does not.
    for (const char* p = b; p < e; ++p) {
      if (!(std::isdigit(static_cast<unsigned char>(*p)) || *p == '-' || *p == '+' || *p == '.' || *p == 'e' ||
            *p == 'E'))
        throw std::runtime_error("json: not a JSON number at " + std::to_string(i));
    }
    j.kind = Number;
    i += static_cast<size_t>(e - b);
    return j;
  }
};

}  // namespace naostack::testing
