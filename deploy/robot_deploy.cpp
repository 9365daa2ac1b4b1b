#include "deploy/robot_deploy.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <ostream>
#include <sstream>

extern char** environ;

namespace naostack::deploy {

namespace fs = std::filesystem;

namespace {

// The binaries a robot needs; the first two are required.
const char* const kRobotBinaries[] = {"naostack", "naostack-node", "naostack-log", "naostack-topic"};

void write_file(const fs::path& p, const std::string& text)
{
  fs::create_directories(p.parent_path());
  std::ofstream out(p);
  if (!out) throw RobotsError("cannot write " + p.string());
  out << text;
}

}  // namespace

std::string shell_quote(const std::vector<std::string>& argv)
{
  std::string out;
  for (const auto& a : argv) {
    if (!out.empty()) out += ' ';
    const bool plain = !a.empty() && a.find_first_not_of(
                                         "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789"
                                         "-_./:=@,+%") == std::string::npos;
    if (plain) {
      out += a;
    } else {
      out += '\'';
      for (char c : a) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
      out += '\'';
    }
  }
  return out;
}

int run_command(const std::vector<std::string>& argv, const std::map<std::string, std::string>& env)
{
  std::vector<std::string> envs;
  for (char** e = environ; e && *e; ++e) {
    const std::string kv = *e;
    const auto k = kv.substr(0, kv.find('='));
    if (!env.count(k)) envs.push_back(kv);
  }
  for (const auto& [k, v] : env) envs.push_back(k + "=" + v);
  std::vector<std::string> args = argv;
  std::vector<char*> a, e;
  for (auto& s : args) a.push_back(s.data());
  a.push_back(nullptr);
  for (auto& s : envs) e.push_back(s.data());
  e.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) return -1;
  if (pid == 0) {
    sigset_t none;
    sigemptyset(&none);
    ::sigprocmask(SIG_SETMASK, &none, nullptr);
    ::execvpe(a[0], a.data(), e.data());
    ::_exit(127);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return -1;
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

std::string capture(const std::vector<std::string>& argv, int* status)
{
  std::string out;
  FILE* f = ::popen((shell_quote(argv) + " 2>/dev/null").c_str(), "r");
  if (!f) {
    if (status) *status = -1;
    return out;
  }
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) out.append(buf, n);
  const int st = ::pclose(f);
  if (status) *status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return out;
}

Step build_step(const DeployOptions& o)
{
  return {"build", {"cmake", "--build", o.build_dir.string(), "-j2", "--target", "naostack", "naostack-node"}, {}};
}

fs::path default_security_dir(const RobotsFile& rf)
{
  fs::path base;
  if (const char* x = std::getenv("XDG_CONFIG_HOME"); x && *x) {
    base = x;
  } else if (const char* h = std::getenv("HOME"); h && *h) {
    base = fs::path(h) / ".config";
  } else {
    throw RobotsError("neither HOME nor XDG_CONFIG_HOME is set: give --security-dir");
  }
  return base / "naostack" / ("team" + std::to_string(rf.team_number) + "-security");
}

namespace {
fs::path security_dir_of(const RobotsFile& rf, const DeployOptions& o)
{
  return o.security_dir.empty() ? default_security_dir(rf) : fs::absolute(o.security_dir);
}
}  // namespace

Step certificates_step(const RobotsFile& rf, const DeployOptions& o)
{
  // Every robot of the file, not only those deployed now: the team's material stays complete.
  Step s{"certificates",
         {"bash", (o.source_dir / "scripts" / "make-team-certs.sh").string(), "--laptop", kLaptopIdentity,
          security_dir_of(rf, o).string(), "team" + std::to_string(rf.team_number)},
         {}};
  for (const auto& r : rf.robots) s.argv.push_back(r.name);
  return s;
}

std::vector<RobotPlan> plan_deploy(const RobotsFile& rf, const DeployOptions& o)
{
  std::vector<const RobotEntry*> chosen;
  if (o.robots.empty()) {
    for (const auto& r : rf.robots) chosen.push_back(&r);
  } else {
    for (const auto& n : o.robots) {
      const auto* r = rf.find(n);
      if (!r) throw RobotsError(rf.file.string() + ": no robot named '" + n + "'");
      chosen.push_back(r);
    }
  }
  const std::string config_hash = hash_tree(o.config_dir, {"robots/"});
  std::vector<RobotPlan> plans;
  for (const auto* r : chosen) {
    RobotPlan p;
    p.robot = *r;
    p.stage = o.build_dir / "deploy-stage" / r->name;
    const bool local = !o.target_dir.empty();
    p.prefix = local ? fs::absolute(o.target_dir / r->name).lexically_normal().string() : rf.prefix;
    const std::string remote = rf.ssh_user + "@" + r->address;
    p.destination = local ? p.prefix + "/" : remote + ":" + rf.prefix + "/";
    p.manifest.robot = r->name;
    p.manifest.player = r->player;
    p.manifest.team = rf.team_number;
    p.manifest.domain = rf.domain;
    p.manifest.version = o.version;
    p.manifest.config_hash = config_hash;
    p.manifest.calibration_hash = hash_tree(o.config_dir / "robots" / r->name);
    p.manifest.deployed_at = o.deployed_at;
    p.manifest.insecure = o.insecure;
    // Discovery peers: every other robot (the robot profile has no multicast, DESIGN.md §7).
    std::string peers;
    for (const auto& other : rf.robots) {
      if (other.name != r->name) peers += (peers.empty() ? "" : ",") + other.address;
    }
    p.env = {{"NAOSTACK_ROBOT", r->name},
             {"NAOSTACK_PLAYER", std::to_string(r->player)},
             {"NAOSTACK_TEAM", std::to_string(rf.team_number)},
             {"NAOSTACK_DOMAIN", std::to_string(rf.domain)},
             {"NAOSTACK_PEERS", peers},
             {"NAOSTACK_PREFIX", p.prefix},
             {"NAOSTACK_INSTALL", rf.install},
             {"NAOSTACK_STACK", p.prefix + "/share/naostack/config/" + rf.stack}};
    if (o.insecure) {
      p.env["NAOSTACK_INSECURE"] = "1";  // every process warns at start; health carries it
    } else {
      p.env["NAOSTACK_SECURITY_DIR"] = p.prefix + "/share/naostack/security";
      p.env["NAOSTACK_SECURITY_IDENTITY"] = r->name;
    }
    const std::string stage_src = p.stage.string() + "/";
    const std::string install = p.prefix + "/share/naostack/deploy/robot-install.sh";
    if (local) {
      p.steps.push_back({"copy", {"rsync", "-a", "--delete", stage_src, p.destination}, {}});
      Step s{"install", {"sh", install, p.prefix}, {}};
      if (!o.restart) s.env["NAOSTACK_NO_RESTART"] = "1";
      p.steps.push_back(s);
    } else {
      const std::string ssh = "ssh -o ConnectTimeout=5 -o BatchMode=yes";
      // The prefix may not exist yet on a fresh robot.
      p.steps.push_back({"copy",
                         {"rsync", "-az", "--delete", "-e", ssh, "--rsync-path", "mkdir -p " + rf.prefix + " && rsync",
                          stage_src, p.destination},
                         {}});
      std::vector<std::string> remote_cmd = {"sh", install, p.prefix};
      std::string cmd = shell_quote(remote_cmd);
      if (!o.restart) cmd = "NAOSTACK_NO_RESTART=1 " + cmd;
      p.steps.push_back({"install", {"ssh", "-o", "ConnectTimeout=5", "-o", "BatchMode=yes", remote, cmd}, {}});
    }
    plans.push_back(std::move(p));
  }
  return plans;
}

void stage(const RobotPlan& p, const RobotsFile& rf, const DeployOptions& o)
{
  std::error_code ec;
  fs::remove_all(p.stage, ec);
  fs::create_directories(p.stage / "bin");
  const fs::path bin = o.build_dir / "bin";
  for (size_t i = 0; i < std::size(kRobotBinaries); ++i) {
    const fs::path b = bin / kRobotBinaries[i];
    if (!fs::exists(b)) {
      if (i < 2) throw RobotsError(b.string() + " is missing: build first (or drop --no-build)");
      continue;
    }
    fs::copy_file(b, p.stage / "bin" / kRobotBinaries[i], fs::copy_options::overwrite_existing);
  }
  const fs::path share = p.stage / "share" / "naostack";
  fs::create_directories(share);
  fs::copy(o.config_dir, share / "config", fs::copy_options::recursive | fs::copy_options::overwrite_existing);
  const fs::path dep = o.source_dir / "deploy";
  fs::create_directories(share / "deploy" / "systemd");
  fs::copy_file(dep / "robot-install.sh", share / "deploy" / "robot-install.sh", fs::copy_options::overwrite_existing);
  fs::copy_file(dep / "compose.yaml", share / "deploy" / "compose.yaml", fs::copy_options::overwrite_existing);
  for (const auto& e : fs::directory_iterator(dep / "systemd")) {
    fs::copy_file(e.path(), share / "deploy" / "systemd" / e.path().filename(), fs::copy_options::overwrite_existing);
  }
  // Identity: the identity node's overlay (config/identity.yaml's keys; every node follows
  // nao/identity, none has the numbers of its own), and the environment every naostack process
  // reads. A substitute has no number until `naostack replace`; a number given at run time is kept
  // in var/identity-kept.yaml, which robot-install.sh removes: a deploy returns to these numbers.
  std::ostringstream id;
  id << "# Written by `naostack deploy` from " << rf.file.filename().string() << " for " << p.robot.name
     << (p.robot.substitute ? " (substitute: no number until `naostack replace`)" : "") << ".\n"
     << "team_number: " << rf.team_number << "\nplayer_number: " << p.robot.deployed_player()
     << "\ngoalkeeper: " << (p.robot.goalkeeper ? "true" : "false") << "\nkept_file: \"" << p.prefix
     << "/var/identity-kept.yaml\"\n";
  write_file(share / "identity" / "identity.yaml", id.str());
  std::ostringstream env;
  env << "# Written by `naostack deploy` for " << p.robot.name << ": read by the systemd units, the compose\n"
      << "# file and robot-install.sh.\n";
  for (const auto& [k, v] : p.env) env << k << "=" << v << "\n";
  write_file(share / "identity" / "robot.env", env.str());
  if (!o.insecure) {
    // The robot's own identity only (never the CA key or another robot's key), owner-only.
    const fs::path from = security_dir_of(rf, o);
    const fs::path to = share / "security";
    fs::create_directories(to);
    fs::permissions(to, fs::perms::owner_all, fs::perm_options::replace);
    const std::string n = p.robot.name;
    for (const std::string& f :
         {std::string("ca.pem"), std::string("governance.p7s"), n + ".pem", n + "_key.pem", n + "_permissions.p7s"}) {
      if (!fs::exists(from / f)) {
        throw RobotsError("DDS Security: " + (from / f).string() + " is missing (scripts/make-team-certs.sh makes it)");
      }
      fs::copy_file(from / f, to / f, fs::copy_options::overwrite_existing);
      fs::permissions(to / f, fs::perms::owner_read | fs::perms::owner_write, fs::perm_options::replace);
    }
  }
  write_file(p.stage / "manifest.yaml", manifest_yaml(p.manifest));
}

int run_deploy(const RobotsFile& rf, const DeployOptions& o, std::ostream& log)
{
  if (o.build) {
    const Step b = build_step(o);
    log << "deploy: " << shell_quote(b.argv) << "\n";
    if (!o.dry_run && run_command(b.argv) != 0) {
      log << "deploy: build failed, nothing deployed\n";
      return 1;
    }
  }
  if (o.insecure) {
    log << "deploy: WARNING: --insecure: DDS Security off on the robots; anyone on their network can read and inject "
           "their topics. For a lab only: preflight says no-go\n";
  } else {
    const Step c = certificates_step(rf, o);
    log << "deploy: " << shell_quote(c.argv) << "\n";
    if (!o.dry_run && run_command(c.argv) != 0) {
      log << "deploy: the team's certificates could not be made, nothing deployed\n";
      return 1;
    }
    const fs::path dir = security_dir_of(rf, o);
    log << "deploy: DDS Security on; the laptop's tools: NAOSTACK_SECURITY_DIR=" << dir.string()
        << " NAOSTACK_SECURITY_IDENTITY=" << kLaptopIdentity << " (" << (dir / "laptop.env").string() << ")\n";
    if (!o.dry_run) {
      write_file(dir / "laptop.env",
                 "# Written by `naostack deploy`: the team laptop's DDS Security identity.\n"
                 "NAOSTACK_SECURITY_DIR=" +
                     dir.string() + "\nNAOSTACK_SECURITY_IDENTITY=" + kLaptopIdentity + "\n");
    }
  }
  const auto plans = plan_deploy(rf, o);
  int failed = 0;
  for (const auto& p : plans) {
    log << "deploy: " << p.robot.name << " (player " << p.robot.player << ", " << p.robot.address << ") -> "
        << p.destination << "\n";
    try {
      if (!o.dry_run) {
        stage(p, rf, o);
        if (!o.target_dir.empty()) fs::create_directories(p.prefix);
      }
    } catch (const std::exception& e) {
      log << "deploy: " << p.robot.name << ": " << e.what() << "\n";
      ++failed;
      continue;
    }
    bool ok = true;
    for (const auto& s : p.steps) {
      std::string envs;
      for (const auto& [k, v] : s.env) envs += k + "=" + v + " ";
      log << "deploy:   " << s.what << ": " << envs << shell_quote(s.argv) << "\n";
      if (o.dry_run) continue;
      const int rc = run_command(s.argv, s.env);
      if (rc != 0) {
        log << "deploy: " << p.robot.name << ": " << s.what << " failed (exit " << rc << ")\n";
        ok = false;
        break;
      }
    }
    if (ok && o.dry_run)
      log << "deploy: " << p.robot.name << ": dry run, nothing done\n";
    else if (ok)
      log << "deploy: " << p.robot.name << " done (build " << o.version << ")\n";
    failed += ok ? 0 : 1;
  }
  return failed == 0 ? 0 : 1;
}

}  // namespace naostack::deploy
