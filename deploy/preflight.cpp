#include "deploy/preflight.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <sstream>

#include <yaml-cpp/yaml.h>

namespace naostack::deploy {

namespace {

constexpr const char* kJoints[25] = {"HeadYaw",    "HeadPitch",   "LShoulderPitch", "LShoulderRoll",  "LElbowYaw",
                                     "LElbowRoll", "LWristYaw",   "LHipYawPitch",   "LHipRoll",       "LHipPitch",
                                     "LKneePitch", "LAnklePitch", "LAnkleRoll",     "RHipRoll",       "RHipPitch",
                                     "RKneePitch", "RAnklePitch", "RAnkleRoll",     "RShoulderPitch", "RShoulderRoll",
                                     "RElbowYaw",  "RElbowRoll",  "RWristYaw",      "LHand",          "RHand"};

std::string pct(double v)
{
  std::ostringstream o;
  o << std::lround(v * 100) << " %";
  return o.str();
}

std::string deg(double v)
{
  std::ostringstream o;
  o << std::fixed << std::setprecision(1) << v << " C";
  return o.str();
}

// The value most robots have (ties: the smallest, so the result is deterministic).
std::string majority(const std::vector<std::string>& values)
{
  std::map<std::string, int> n;
  for (const auto& v : values) {
    if (!v.empty()) ++n[v];
  }
  std::string best;
  int count = 0;
  for (const auto& [v, c] : n) {
    if (c > count) {
      best = v;
      count = c;
    }
  }
  return best;
}

uint64_t fnv(uint64_t h, const char* data, size_t n)
{
  for (size_t i = 0; i < n; ++i) {
    h ^= static_cast<unsigned char>(data[i]);
    h *= 1099511628211ull;
  }
  return h;
}

}  // namespace

const char* joint_name(int i)
{
  return i >= 0 && i < 25 ? kJoints[i] : "?";
}

std::string hash_tree(const std::filesystem::path& dir, const std::vector<std::string>& exclude)
{
  if (!std::filesystem::is_directory(dir)) return "none";
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    const auto rel = std::filesystem::relative(e.path(), dir).generic_string();
    bool skip = false;
    for (const auto& x : exclude) skip = skip || rel.rfind(x, 0) == 0;
    if (!skip) files.push_back(rel);
  }
  std::sort(files.begin(), files.end());
  uint64_t h = 14695981039346656037ull;
  for (const auto& f : files) {
    h = fnv(h, f.data(), f.size() + 1);  // with the terminating 0 as separator
    std::ifstream in(dir / f, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    h = fnv(h, bytes.data(), bytes.size());
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

std::optional<Manifest> parse_manifest(const std::string& yaml)
{
  try {
    const auto n = YAML::Load(yaml);
    if (!n.IsMap()) return std::nullopt;
    Manifest m;
    auto s = [&n](const char* k) { return n[k] ? n[k].as<std::string>() : std::string(); };
    auto i = [&n](const char* k) { return n[k] ? n[k].as<int>() : 0; };
    m.robot = s("robot");
    m.player = i("player");
    m.team = i("team");
    m.domain = i("domain");
    m.version = s("version");
    m.config_hash = s("config_hash");
    m.calibration_hash = s("calibration_hash");
    m.deployed_at = s("deployed_at");
    m.insecure = s("security") == "insecure";
    if (m.robot.empty() || m.version.empty()) return std::nullopt;
    return m;
  } catch (const YAML::Exception&) {
    return std::nullopt;
  }
}

std::string manifest_yaml(const Manifest& m)
{
  YAML::Emitter e;
  e << YAML::BeginMap;
  e << YAML::Key << "robot" << YAML::Value << m.robot;
  e << YAML::Key << "player" << YAML::Value << m.player;
  e << YAML::Key << "team" << YAML::Value << m.team;
  e << YAML::Key << "domain" << YAML::Value << m.domain;
  e << YAML::Key << "version" << YAML::Value << YAML::DoubleQuoted << m.version;
  e << YAML::Key << "config_hash" << YAML::Value << YAML::DoubleQuoted << m.config_hash;
  e << YAML::Key << "calibration_hash" << YAML::Value << YAML::DoubleQuoted << m.calibration_hash;
  e << YAML::Key << "deployed_at" << YAML::Value << YAML::DoubleQuoted << m.deployed_at;
  e << YAML::Key << "security" << YAML::Value << (m.insecure ? "insecure" : "dds-security");
  e << YAML::EndMap;
  return std::string("# Written by `naostack deploy`; read by `naostack preflight`.\n") + e.c_str() + "\n";
}

std::vector<Verdict> evaluate(const PreflightInput& in)
{
  const RobotsFile& rf = *in.robots;
  const auto& lim = rf.preflight;
  // The team's build and config: what most robots run. A robot that differs is the odd one out.
  std::vector<std::string> versions, config_hashes;
  for (const auto& r : rf.robots) {
    if (auto it = in.health.find(r.name); it != in.health.end()) versions.push_back(it->second.software_version);
    if (auto it = in.manifests.find(r.name); it != in.manifests.end() && it->second) {
      config_hashes.push_back(it->second->config_hash);
    }
  }
  const std::string team_version = majority(versions);
  const std::string team_config = majority(config_hashes);

  std::vector<Verdict> out;
  for (const auto& r : rf.robots) {
    Verdict v;
    v.robot = r.name;
    auto no = [&v](const std::string& why) {
      v.go = false;
      v.reasons.push_back(why);
    };
    // Configuration of the robot entry itself: domain and network settings.
    for (const auto& p : network_problems(rf, r)) no(p);
    if (in.domain != rf.domain) {
      no("preflight listened on DDS domain " + std::to_string(in.domain) + ", robots.yaml says " +
         std::to_string(rf.domain));
    }

    const auto h = in.health.find(r.name);
    if (h == in.health.end()) {
      std::ostringstream w;
      w << std::setprecision(2) << lim.health_wait_s;
      no("no team/health within " + w.str() + " s (not booted, health not running, wrong DDS domain or network)");
    } else {
      const HealthReport& hr = h->second;
      v.version = hr.software_version;
      v.battery = hr.battery_charge;
      if (hr.team != rf.team_number) {
        no("reports team " + std::to_string(hr.team) + ", robots.yaml says " + std::to_string(rf.team_number));
      }
      // A substitute is ready without a number (naostack replace gives it one) or with the one of
      // the robot it replaced.
      if (hr.player != r.player && !(r.substitute && hr.player == 0)) {
        no("reports player " + std::to_string(hr.player) + ", robots.yaml says " + std::to_string(r.player));
      }
      if (!std::isfinite(hr.battery_charge)) {
        no("battery charge unknown (not a number)");
      } else if (hr.battery_charge < lim.min_battery_charge) {
        no("battery " + pct(hr.battery_charge) + " < " + pct(lim.min_battery_charge) +
           (hr.battery_charging ? " (charging)" : ""));
      }
      int hottest = 0;
      for (int j = 1; j < 25; ++j) {
        if (hr.joint_temperature_c[j] > hr.joint_temperature_c[hottest]) hottest = j;
      }
      v.hottest_c = hr.joint_temperature_c[hottest];
      v.hottest_joint = joint_name(hottest);
      for (int j = 0; j < 25; ++j) {
        const float t = hr.joint_temperature_c[j];
        if (!std::isfinite(t) || t > lim.max_joint_temperature_c) {
          no(std::string(joint_name(j)) + " " + (std::isfinite(t) ? deg(t) : std::string("temperature unknown")) +
             " > " + deg(lim.max_joint_temperature_c));
        }
      }
      if (hr.software_version.empty()) {
        no("reports no software version");
      } else {
        if (hr.software_version != team_version) {
          no("build " + hr.software_version + " differs from the team's " + team_version);
        }
        if (!was_played(in.played, hr.software_version)) {
          no("build " + hr.software_version + " never played a test game (not in " +
             rf.played_builds.filename().string() + ")");
        }
      }
      if (hr.insecure) {
        no("runs without DDS Security (deployed --insecure): anyone on the network can read and inject its topics");
      }
      if (std::find(hr.warning_names.begin(), hr.warning_names.end(), "field_color") != hr.warning_names.end()) {
        // Paper §5: a wrong colour calibration is the first of the mistakes that make all robots blind.
        auto pct = [](float c) { return std::isfinite(c) ? std::to_string(std::lround(c * 100)) + " %" : "none"; };
        no("field-colour model not confident (upper " + pct(hr.field_color_confidence[0]) + ", lower " +
           pct(hr.field_color_confidence[1]) + "): it cannot tell the field from the rest");
      }
      for (const auto& w : hr.warning_names) v.notes.push_back("health warning: " + w);
    }

    // What was deployed, against what runs and what is here.
    const auto m = in.manifests.find(r.name);
    if (m == in.manifests.end() || !m->second) {
      std::string why = "no deploy manifest";
      if (auto e = in.manifest_errors.find(r.name); e != in.manifest_errors.end()) why += " (" + e->second + ")";
      if (lim.require_manifest)
        no(why);
      else
        v.notes.push_back(why);
    } else {
      const Manifest& mf = *m->second;
      v.config_hash = mf.config_hash;
      v.calibration_hash = mf.calibration_hash;
      if (mf.robot != r.name) no("manifest is robot " + mf.robot + "'s");
      if (mf.player != r.player)
        no("deployed as player " + std::to_string(mf.player) + ", robots.yaml says " + std::to_string(r.player));
      if (mf.team != rf.team_number) no("deployed for team " + std::to_string(mf.team));
      if (mf.domain != rf.domain) no("deployed for DDS domain " + std::to_string(mf.domain));
      if (mf.insecure) no("deployed with --insecure (no DDS Security): deploy again without it for a game");
      if (h != in.health.end() && !h->second.software_version.empty() && mf.version != h->second.software_version) {
        no("runs build " + h->second.software_version + " but " + mf.version + " was deployed (not restarted?)");
      }
      if (mf.config_hash != team_config) {
        no("config " + mf.config_hash + " differs from the team's " + team_config);
      } else if (!in.local_config_hash.empty() && mf.config_hash != in.local_config_hash) {
        v.notes.push_back("config changed here since deploy (" + in.local_config_hash + ")");
      }
      if (auto c = in.local_calibration_hash.find(r.name);
          c != in.local_calibration_hash.end() && mf.calibration_hash != c->second) {
        no("calibration " + mf.calibration_hash + " is not the current one " + c->second + ": deploy again");
      }
    }
    out.push_back(std::move(v));
  }
  return out;
}

std::string format(const std::vector<Verdict>& verdicts)
{
  std::ostringstream o;
  size_t go = 0;
  for (const auto& v : verdicts) {
    o << std::left << std::setw(12) << v.robot << (v.go ? "GO    " : "NO-GO ");
    o << " build " << (v.version.empty() ? "?" : v.version);
    if (v.battery >= 0) o << ", battery " << pct(v.battery);
    if (v.hottest_c >= 0) o << ", hottest " << v.hottest_joint << " " << deg(v.hottest_c);
    if (!v.config_hash.empty()) o << ", config " << v.config_hash << ", calibration " << v.calibration_hash;
    o << "\n";
    for (const auto& r : v.reasons) o << "    no-go: " << r << "\n";
    for (const auto& n : v.notes) o << "    note:  " << n << "\n";
    go += v.go;
  }
  o << go << " of " << verdicts.size() << " robots go\n";
  return o.str();
}

}  // namespace naostack::deploy
