#include "deploy/robots.hpp"

#include <arpa/inet.h>

#include <fstream>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

namespace naostack::deploy {

namespace {

[[noreturn]] void fail(const std::filesystem::path& f, const std::string& where, const std::string& what)
{
  throw RobotsError(f.string() + ": " + (where.empty() ? "" : where + ": ") + what);
}

template <class T>
void get(const YAML::Node& n, const char* key, T& out, const std::filesystem::path& f, const std::string& where)
{
  const auto v = n[key];
  if (!v || v.IsNull()) return;
  try {
    out = v.as<T>();
  } catch (const YAML::Exception&) {
    fail(f, where, std::string("key '") + key + "': wrong type");
  }
}

void check_keys(const YAML::Node& n, const std::set<std::string>& allowed, const std::filesystem::path& f,
                const std::string& where)
{
  for (const auto& kv : n) {
    const auto k = kv.first.as<std::string>();
    if (!allowed.count(k)) fail(f, where, "unknown key '" + k + "'");
  }
}

bool parse_ipv4(const std::string& s, uint32_t& out)
{
  in_addr a{};
  if (inet_pton(AF_INET, s.c_str(), &a) != 1) return false;
  out = ntohl(a.s_addr);
  return true;
}

}  // namespace

const RobotEntry* RobotsFile::find(const std::string& name) const
{
  for (const auto& r : robots) {
    if (r.name == name) return &r;
  }
  return nullptr;
}

RobotsFile parse_robots(const std::string& yaml, const std::filesystem::path& origin)
{
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    fail(origin, "", "YAML error at line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  if (!root.IsMap()) fail(origin, "", "expected a map");
  check_keys(root, {"team_number", "domain", "network", "played_builds", "preflight", "robots", "stack"}, origin, "");
  RobotsFile f;
  f.file = origin;
  get(root, "team_number", f.team_number, origin, "");
  get(root, "domain", f.domain, origin, "");
  get(root, "stack", f.stack, origin, "");
  if (f.team_number < 1 || f.team_number > 255) fail(origin, "", "team_number must be 1..255");
  if (f.domain < 0 || f.domain > 232) fail(origin, "", "domain must be 0..232");
  if (const auto n = root["network"]) {
    check_keys(n, {"subnet", "ssh_user", "prefix", "install"}, origin, "network");
    get(n, "subnet", f.subnet, origin, "network");
    get(n, "ssh_user", f.ssh_user, origin, "network");
    get(n, "prefix", f.prefix, origin, "network");
    get(n, "install", f.install, origin, "network");
  }
  if (f.install != "systemd" && f.install != "compose") fail(origin, "network", "install must be systemd or compose");
  std::string played = "played_builds.yaml";
  get(root, "played_builds", played, origin, "");
  f.played_builds =
      std::filesystem::path(played).is_absolute() ? std::filesystem::path(played) : origin.parent_path() / played;
  if (const auto n = root["preflight"]) {
    check_keys(n, {"health_wait_s", "min_battery_charge", "max_joint_temperature_c", "require_manifest"}, origin,
               "preflight");
    get(n, "health_wait_s", f.preflight.health_wait_s, origin, "preflight");
    get(n, "min_battery_charge", f.preflight.min_battery_charge, origin, "preflight");
    get(n, "max_joint_temperature_c", f.preflight.max_joint_temperature_c, origin, "preflight");
    get(n, "require_manifest", f.preflight.require_manifest, origin, "preflight");
  }
  const auto rs = root["robots"];
  if (!rs || !rs.IsSequence() || rs.size() == 0) fail(origin, "", "robots: expected a non-empty list");
  std::set<std::string> names;
  for (size_t i = 0; i < rs.size(); ++i) {
    const std::string where = "robots[" + std::to_string(i) + "]";
    check_keys(rs[i], {"name", "address", "player", "substitute", "goalkeeper"}, origin, where);
    RobotEntry r;
    get(rs[i], "name", r.name, origin, where);
    get(rs[i], "address", r.address, origin, where);
    get(rs[i], "player", r.player, origin, where);
    get(rs[i], "substitute", r.substitute, origin, where);
    r.goalkeeper = r.player == 1 && !r.substitute;
    get(rs[i], "goalkeeper", r.goalkeeper, origin, where);
    if (r.goalkeeper && r.substitute)
      fail(origin, where + " (" + r.name + ")", "a substitute has no number to keep goal with (goalkeeper: false)");
    if (r.name.empty() || r.name.size() > 31) fail(origin, where, "name must be 1..31 characters");
    if (!names.insert(r.name).second) fail(origin, where, "robot name '" + r.name + "' is used twice");
    if (r.player < 1 || r.player > 20) fail(origin, where + " (" + r.name + ")", "player must be 1..20");
    if (r.address.empty()) fail(origin, where + " (" + r.name + ")", "address missing");
    f.robots.push_back(r);
  }
  return f;
}

RobotsFile load_robots(const std::filesystem::path& file)
{
  std::ifstream in(file);
  if (!in) throw RobotsError(file.string() + ": cannot read the robots file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_robots(ss.str(), file);
}

std::vector<std::string> network_problems(const RobotsFile& f, const RobotEntry& r)
{
  std::vector<std::string> out;
  uint32_t a = 0;
  if (!parse_ipv4(r.address, a)) {
    out.push_back("address '" + r.address + "' is not IPv4");
    return out;
  }
  if (!f.subnet.empty()) {
    const auto slash = f.subnet.find('/');
    uint32_t net = 0;
    int bits = 32;
    if (slash != std::string::npos) bits = std::atoi(f.subnet.c_str() + slash + 1);
    if (!parse_ipv4(f.subnet.substr(0, slash), net) || bits < 0 || bits > 32) {
      out.push_back("subnet '" + f.subnet + "' is not a.b.c.d/n");
    } else {
      const uint32_t mask = bits == 0 ? 0 : ~uint32_t{0} << (32 - bits);
      if ((a & mask) != (net & mask)) out.push_back("address " + r.address + " is outside the team subnet " + f.subnet);
    }
  }
  for (const auto& o : f.robots) {
    if (&o == &r) continue;
    if (o.address == r.address) out.push_back("address " + r.address + " is also " + o.name + "'s");
    if (o.player == r.player && !o.substitute && !r.substitute) {
      out.push_back("player " + std::to_string(r.player) + " is also " + o.name + "'s");
    }
  }
  return out;
}

std::vector<PlayedBuild> load_played(const std::filesystem::path& file)
{
  std::vector<PlayedBuild> out;
  if (!std::filesystem::exists(file)) return out;
  YAML::Node root;
  try {
    root = YAML::LoadFile(file.string());
  } catch (const YAML::Exception& e) {
    throw RobotsError(file.string() + ": YAML error at line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  const auto list = root["played"];
  if (!list || list.IsNull()) return out;
  if (!list.IsSequence()) throw RobotsError(file.string() + ": 'played' must be a list");
  for (const auto& e : list) {
    PlayedBuild b;
    if (e["version"]) b.version = e["version"].as<std::string>();
    if (e["date"]) b.date = e["date"].as<std::string>();
    if (e["note"]) b.note = e["note"].as<std::string>();
    if (!b.version.empty()) out.push_back(b);
  }
  return out;
}

void append_played(const std::filesystem::path& file, const PlayedBuild& b)
{
  const bool fresh = !std::filesystem::exists(file) || std::filesystem::file_size(file) == 0;
  std::ofstream out(file, std::ios::app);
  if (!out) throw RobotsError(file.string() + ": cannot write");
  if (fresh) {
    out << "# Builds that played a test game or a match (`naostack played VERSION`); preflight calls\n"
           "# any other build no-go (paper §5.1).\nplayed:\n";
  }
  YAML::Emitter e;
  e << YAML::DoubleQuoted << b.version;
  YAML::Emitter d;
  d << YAML::DoubleQuoted << b.date;
  YAML::Emitter n;
  n << YAML::DoubleQuoted << b.note;
  out << "  - {version: " << e.c_str() << ", date: " << d.c_str() << ", note: " << n.c_str() << "}\n";
}

bool was_played(const std::vector<PlayedBuild>& played, const std::string& version)
{
  for (const auto& p : played) {
    if (!version.empty() && p.version == version) return true;
  }
  return false;
}

}  // namespace naostack::deploy
