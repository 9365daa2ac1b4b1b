// What a node is, as recorded while it is constructed: its inputs and outputs (topic, type, QoS
// profile, partition), its timers and its declared parameters with their limits and values.
// `naostack-node --describe NODE [--json|--markdown]` prints it; the stack check and the README
// check (test/unit/runtime, test/integration/spine) compare it with the stack files and READMEs.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "services/runtime/param_table.hpp"

namespace naostack::runtime {

struct EndpointInfo {
  std::string topic;
  std::string type;       // DDS type name
  std::string profile;    // QoS profile
  std::string partition;  // "" = the robot's own; "*" = every robot
};

struct TimerInfo {
  double period_s = 0;
  std::string what;
};

struct NodeDescription {
  std::string node;
  std::vector<EndpointInfo> inputs;
  std::vector<EndpointInfo> outputs;
  std::vector<TimerInfo> timers;
  std::vector<ParamInfo> params;
};

// {"node": ..., "inputs": [{"topic", "type", "profile", "partition"}], "outputs": [...],
//  "timers": [{"period_s", "what"}], "params": [{"key", "type", "limits", "unit", "doc", "value"}]}
std::string to_json(const NodeDescription& d);
// `s` as a JSON string, quotes included; `html_safe` escapes <, > and & too (JSON inside a web
// page). The one JSON string writer of naostack's JSON (descriptions, the monitor).
void append_json_string(std::string& out, std::string_view s, bool html_safe = false);
std::string to_json(const std::vector<NodeDescription>& ds);
// The README section: inputs, outputs, timers and a parameter table, as Markdown.
std::string to_markdown(const NodeDescription& d);

}  // namespace naostack::runtime
