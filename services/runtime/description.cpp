#include "services/runtime/description.hpp"

#include <cstdio>

namespace naostack::runtime {
namespace {

std::string quoted(const std::string& s)
{
  std::string out;
  append_json_string(out, s);
  return out;
}

std::string endpoints_json(const std::vector<EndpointInfo>& es)
{
  std::string out = "[";
  for (size_t i = 0; i < es.size(); ++i) {
    const auto& e = es[i];
    out += (i ? ", " : "") + std::string("{\"topic\": ") + quoted(e.topic) + ", \"type\": " + quoted(e.type) +
           ", \"profile\": " + quoted(e.profile) + ", \"partition\": " + quoted(e.partition) + "}";
  }
  return out + "]";
}

// A table cell: no line breaks, no unescaped pipes.
std::string cell(const std::string& s)
{
  std::string out;
  for (const char c : s) {
    if (c == '|') {
      out += "\\|";
    } else if (c == '\n') {
      out += ' ';
    } else {
      out += c;
    }
  }
  return out;
}

std::string endpoints_markdown(const std::vector<EndpointInfo>& es)
{
  if (es.empty()) return "none\n";
  std::string out = "| topic | type | QoS profile |\n|---|---|---|\n";
  for (const auto& e : es) {
    out += "| `" + e.topic + "`" + (e.partition == "*" ? " (every robot)" : "") + " | `" + e.type + "` | " + e.profile +
           " |\n";
  }
  return out;
}

}  // namespace

void append_json_string(std::string& out, std::string_view s, bool html_safe)
{
  out += '"';
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\t':
        out += "\\t";
        break;
      case '<':
        if (html_safe) {
          out += "\\u003c";
        } else {
          out += ch;
        }
        break;
      case '>':
        if (html_safe) {
          out += "\\u003e";
        } else {
          out += ch;
        }
        break;
      case '&':
        if (html_safe) {
          out += "\\u0026";
        } else {
          out += ch;
        }
        break;
      default:
        if (c < 0x20 || c == 0x7f) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out += ch;
        }
    }
  }
  out += '"';
}

std::string to_json(const NodeDescription& d)
{
  std::string out = "{\"node\": " + quoted(d.node) + ", \"inputs\": " + endpoints_json(d.inputs) +
                    ", \"outputs\": " + endpoints_json(d.outputs) + ", \"timers\": [";
  for (size_t i = 0; i < d.timers.size(); ++i) {
    out += (i ? ", " : "") + std::string("{\"period_s\": ") + Limits::show(d.timers[i].period_s) +
           ", \"what\": " + quoted(d.timers[i].what) + "}";
  }
  out += "], \"params\": [";
  for (size_t i = 0; i < d.params.size(); ++i) {
    const auto& p = d.params[i];
    out += (i ? ", " : "") + std::string("{\"key\": ") + quoted(p.key) + ", \"type\": " + quoted(p.type) +
           ", \"limits\": " + quoted(p.limits) + ", \"unit\": " + quoted(p.unit) + ", \"doc\": " + quoted(p.doc) +
           ", \"value\": " + quoted(p.value) + "}";
  }
  return out + "]}";
}

std::string to_json(const std::vector<NodeDescription>& ds)
{
  std::string out = "[";
  for (size_t i = 0; i < ds.size(); ++i) out += (i ? ",\n " : "") + to_json(ds[i]);
  return out + "]\n";
}

std::string to_markdown(const NodeDescription& d)
{
  std::string out = "Inputs of node `" + d.node + "`:\n\n" + endpoints_markdown(d.inputs) + "\nOutputs:\n\n" +
                    endpoints_markdown(d.outputs) + "\nTimers: ";
  if (d.timers.empty()) out += "none";
  for (size_t i = 0; i < d.timers.size(); ++i) {
    out += (i ? ", " : "") + Limits::show(d.timers[i].period_s) + " s" +
           (d.timers[i].what.empty() ? "" : " (" + d.timers[i].what + ")");
  }
  out += "\n\nParameters (`config/" + d.node + ".yaml`; the values there are the defaults):\n\n";
  if (d.params.empty()) return out + "none\n";
  out += "| key | type | limits | unit | meaning |\n|---|---|---|---|---|\n";
  for (const auto& p : d.params) {
    out +=
        "| `" + p.key + "` | " + p.type + " | " + cell(p.limits) + " | " + cell(p.unit) + " | " + cell(p.doc) + " |\n";
  }
  return out;
}

}  // namespace naostack::runtime
