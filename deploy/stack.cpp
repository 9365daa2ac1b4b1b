#include "deploy/stack.hpp"

#include <fstream>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

namespace naostack::deploy {

namespace {

struct Ctx {
  std::string origin;
  std::string where;  // "" or "processes[2] (sim)"
  [[noreturn]] void fail(const std::string& key, const std::string& what) const
  {
    std::string w = origin + ": ";
    if (!where.empty()) w += where + ": ";
    if (!key.empty()) w += "key '" + key + "': ";
    throw StackError(w + what);
  }
};

void check_keys(const YAML::Node& n, const std::set<std::string>& allowed, const Ctx& c)
{
  for (const auto& kv : n) {
    const auto k = kv.first.as<std::string>();
    if (!allowed.count(k)) {
      std::string list;
      for (const auto& a : allowed) list += " " + a;
      c.fail(k, "unknown key (known:" + list + ")");
    }
  }
}

template <class T> T scalar(const YAML::Node& n, const std::string& key, const Ctx& c)
{
  try {
    return n.as<T>();
  } catch (const YAML::Exception&) {
    c.fail(key, "expected " + std::string(std::is_same_v<T, std::string> ? "a string"
                                          : std::is_same_v<T, bool>      ? "true or false"
                                          : std::is_integral_v<T>        ? "an integer"
                                                                         : "a number"));
  }
}

template <class T> void opt(const YAML::Node& parent, const std::string& key, T& out, const Ctx& c)
{
  if (const auto n = parent[key]; n && !n.IsNull()) out = scalar<T>(n, key, c);
}

std::vector<std::string> string_list(const YAML::Node& n, const std::string& key, const Ctx& c)
{
  std::vector<std::string> out;
  if (!n || n.IsNull()) return out;
  if (n.IsScalar()) {
    // "a,b" is allowed for node lists: the same spelling as `naostack-node a,b`.
    std::stringstream ss(n.as<std::string>());
    std::string item;
    while (std::getline(ss, item, ',')) {
      if (!item.empty()) out.push_back(item);
    }
    return out;
  }
  if (!n.IsSequence()) c.fail(key, "expected a list");
  for (const auto& e : n) out.push_back(scalar<std::string>(e, key, c));
  return out;
}

void parse_restart(const YAML::Node& n, RestartPolicy& r, const Ctx& c)
{
  if (!n || n.IsNull()) return;
  if (n.IsScalar()) {
    r.enabled = scalar<bool>(n, "restart", c);
    return;
  }
  if (!n.IsMap()) c.fail("restart", "expected true/false or a map");
  check_keys(n,
             {"enabled", "initial_backoff_s", "max_backoff_s", "backoff_factor", "max_restarts", "window_s",
              "reset_after_s"},
             c);
  opt(n, "enabled", r.enabled, c);
  opt(n, "initial_backoff_s", r.initial_backoff_s, c);
  opt(n, "max_backoff_s", r.max_backoff_s, c);
  opt(n, "backoff_factor", r.backoff_factor, c);
  opt(n, "max_restarts", r.max_restarts, c);
  opt(n, "window_s", r.window_s, c);
  opt(n, "reset_after_s", r.reset_after_s, c);
  if (r.initial_backoff_s < 0 || r.max_backoff_s < r.initial_backoff_s) {
    c.fail("restart", "need 0 <= initial_backoff_s <= max_backoff_s");
  }
  if (r.backoff_factor < 1.0) c.fail("restart.backoff_factor", "must be >= 1");
  if (r.max_restarts < 0) c.fail("restart.max_restarts", "must be >= 0");
}

}  // namespace

bool known_profile(const std::string& profile)
{
  return profile == "loopback" || profile == "robot";
}

bool network_profile(const std::string& profile)
{
  return profile != "loopback";
}

std::string process_profile(const ProcessSpec& p, const std::string& stack_default)
{
  return p.profile.empty() ? stack_default : p.profile;
}

std::string substitute(const std::string& s, const std::string& robot, const std::string& config_dir)
{
  std::string out = s;
  auto rep = [&out](const std::string& from, const std::string& to) {
    for (size_t p = out.find(from); p != std::string::npos; p = out.find(from, p + to.size())) {
      out.replace(p, from.size(), to);
    }
  };
  rep("${robot}", robot);
  rep("${config}", config_dir);
  return out;
}

Stack parse_stack(const std::string& yaml, const std::string& origin)
{
  Ctx c{origin, ""};
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    throw StackError(origin + ": YAML error at line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  if (!root.IsMap()) c.fail("", "expected a map with 'stack' and 'processes'");
  check_keys(root,
             {"stack", "robot", "profile", "domain", "ready_timeout_s", "game_mode", "restart", "processes",
              "from_outside"},
             c);
  Stack s;
  s.file = origin;
  if (!root["stack"]) c.fail("stack", "missing (the stack's name)");
  s.name = scalar<std::string>(root["stack"], "stack", c);
  opt(root, "robot", s.robot, c);
  opt(root, "profile", s.profile, c);
  opt(root, "domain", s.domain, c);
  opt(root, "ready_timeout_s", s.ready_timeout_s, c);
  opt(root, "game_mode", s.game_mode, c);
  if (!known_profile(s.profile)) c.fail("profile", "must be loopback or robot");
  if (s.domain < -1 || s.domain > 232) c.fail("domain", "must be 0..232");
  if (const auto fo = root["from_outside"]; fo && !fo.IsNull()) {
    if (!fo.IsMap()) c.fail("from_outside", "expected a map topic: where it comes from");
    for (const auto& kv : fo) {
      const auto why = scalar<std::string>(kv.second, "from_outside", c);
      if (why.empty()) c.fail("from_outside", "say where " + kv.first.as<std::string>() + " comes from");
      s.from_outside[kv.first.as<std::string>()] = why;
    }
  }
  RestartPolicy defaults;
  parse_restart(root["restart"], defaults, c);
  const auto procs = root["processes"];
  if (!procs || !procs.IsSequence() || procs.size() == 0) c.fail("processes", "expected a non-empty list");
  std::set<std::string> names;
  for (size_t i = 0; i < procs.size(); ++i) {
    const auto p = procs[i];
    Ctx pc{origin, "processes[" + std::to_string(i) + "]"};
    if (!p.IsMap()) pc.fail("", "expected a map");
    ProcessSpec ps;
    ps.restart = defaults;
    ps.nodes = string_list(p["nodes"], "nodes", pc);
    opt(p, "exec", ps.exec, pc);
    ps.name = ps.exec.empty() ? "" : std::filesystem::path(ps.exec).filename().string();
    if (!ps.nodes.empty()) {
      ps.name.clear();
      for (const auto& n : ps.nodes) ps.name += (ps.name.empty() ? "" : ",") + n;
    }
    opt(p, "name", ps.name, pc);
    pc.where += " (" + ps.name + ")";
    check_keys(p,
               {"name", "nodes", "exec", "args", "env", "optional", "wait_ready", "ready", "ready_topic", "cpus",
                "nice", "realtime_priority", "overlays", "restart", "stop_timeout_s", "services", "profile",
                "hold_stop_signals"},
               pc);
    if (ps.nodes.empty() == ps.exec.empty()) pc.fail("", "give exactly one of 'nodes' (naostack-node) or 'exec'");
    if (ps.name.empty() || ps.name.size() > 31) pc.fail("name", "must be 1..31 characters");
    if (!names.insert(ps.name).second) pc.fail("name", "'" + ps.name + "' is used twice");
    ps.args = string_list(p["args"], "args", pc);
    if (const auto e = p["env"]; e && !e.IsNull()) {
      if (!e.IsMap()) pc.fail("env", "expected a map NAME: value");
      for (const auto& kv : e) ps.env[kv.first.as<std::string>()] = scalar<std::string>(kv.second, "env", pc);
    }
    opt(p, "optional", ps.optional, pc);
    opt(p, "wait_ready", ps.wait_ready, pc);
    ps.services = string_list(p["services"], "services", pc);
    if (ps.services.empty()) ps.services = ps.nodes;
    std::string ready = ps.services.empty() ? "started" : "status";
    opt(p, "ready", ready, pc);
    opt(p, "ready_topic", ps.ready_topic, pc);
    if (ready == "status") {
      if (ps.services.empty()) {
        pc.fail("ready",
                "'status' needs nodes, or for an executable 'services' (the names it publishes "
                "nao/service_status as)");
      }
      ps.ready = ReadyKind::status;
    } else if (ready == "topic") {
      if (ps.ready_topic.empty()) pc.fail("ready_topic", "missing for ready: topic");
      ps.ready = ReadyKind::topic;
    } else if (ready == "started") {
      ps.ready = ReadyKind::started;
    } else {
      pc.fail("ready", "must be status, topic or started, got '" + ready + "'");
    }
    if (const auto cpus = p["cpus"]; cpus && !cpus.IsNull()) {
      if (!cpus.IsSequence()) pc.fail("cpus", "expected a list of CPU numbers");
      for (const auto& cpu : cpus) {
        const int v = scalar<int>(cpu, "cpus", pc);
        if (v < 0 || v > 1023) pc.fail("cpus", "CPU numbers are 0..1023");
        ps.cpus.push_back(v);
      }
    }
    opt(p, "nice", ps.nice, pc);
    opt(p, "realtime_priority", ps.realtime_priority, pc);
    if (ps.nice < -20 || ps.nice > 19) pc.fail("nice", "must be -20..19");
    if (ps.realtime_priority < 0 || ps.realtime_priority > 99) pc.fail("realtime_priority", "must be 0..99");
    ps.overlays = string_list(p["overlays"], "overlays", pc);
    opt(p, "profile", ps.profile, pc);
    if (!ps.profile.empty() && !known_profile(ps.profile)) pc.fail("profile", "must be loopback or robot");
    if (!ps.profile.empty() && ps.nodes.empty()) {
      pc.fail("profile", "only for naostack-node processes ('nodes'); an executable takes its own options");
    }
    parse_restart(p["restart"], ps.restart, pc);
    opt(p, "stop_timeout_s", ps.stop_timeout_s, pc);
    if (ps.stop_timeout_s <= 0) pc.fail("stop_timeout_s", "must be > 0");
    ps.hold_stop_signals = !ps.nodes.empty();
    opt(p, "hold_stop_signals", ps.hold_stop_signals, pc);
    if (!ps.nodes.empty() && !ps.hold_stop_signals) {
      pc.fail("hold_stop_signals", "naostack-node always collects its stop signals; leave it out or true");
    }
    s.processes.push_back(std::move(ps));
  }
  return s;
}

Stack load_stack(const std::filesystem::path& file)
{
  std::ifstream in(file);
  if (!in) throw StackError(file.string() + ": cannot read the stack file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_stack(ss.str(), file.string());
}

}  // namespace naostack::deploy
