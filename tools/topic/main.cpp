// naostack-topic: list, echo, measure and publish naostack topics, as `ros2 topic` does.
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstring>
#include <iostream>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "nao_reflect.hpp"
#include "services/runtime/any_endpoint.hpp"
#include "services/runtime/host.hpp"
#include "tools/topic/topic_nodes.hpp"

namespace {

using namespace naostack;

const char* kUsage =
    "usage: naostack-topic <command> [options]\n"
    "\n"
    "commands:\n"
    "  list                 the naostack topics: name, type, QoS profile, what they carry\n"
    "  types                the topic types of idl/nao.idl\n"
    "  echo TOPIC           print each sample as one JSON line\n"
    "  hz TOPIC             print the measured rate once per window (JSON)\n"
    "  pub TOPIC|all        publish deterministic pattern samples (for tests and wiring checks)\n"
    "\n"
    "options:\n"
    "  --robot NAME         robot (DDS partition) to use; default $NAOSTACK_ROBOT or host name\n"
    "  --all-robots         echo/hz: listen to every robot (partition \"*\")\n"
    "  --domain N           DDS domain id; default $NAOSTACK_DOMAIN or 0\n"
    "  --profile NAME       participant profile (loopback | robot); default loopback\n"
    "  --config-dir DIR     config folder; default $NAOSTACK_CONFIG_DIR\n"
    "  --count N            echo: stop after N samples; pub: publish N rounds (0: forever)\n"
    "  --timeout S          echo/hz: stop after S seconds (exit 1 if echo got nothing)\n"
    "  --full               echo: print arrays in full (default: arrays over 64 elements summarised)\n"
    "  --window S           hz: window length in seconds (default 1)\n"
    "  --rate HZ            pub: rounds per second (default 10)\n"
    "  --seed N             pub: pattern seed (default 1)\n";

std::atomic<bool> g_stop{false};
void on_signal(int)
{
  g_stop = true;
}

struct Options {
  std::string command;
  std::string topic;
  runtime::ParticipantOptions participant;
  bool all_robots = false;
  long count = 0;
  double timeout_s = 0;
  bool full = false;
  double window_s = 1.0;
  double rate_hz = 10.0;
  uint32_t seed = 1;
};

int fail(const std::string& msg)
{
  std::cerr << "naostack-topic: " << msg << "\n";
  return 2;
}

const topics::TopicSpec* lookup(const std::string& name)
{
  const auto* spec = topics::find(name);
  if (!spec) {
    std::cerr << "naostack-topic: unknown topic '" << name << "'; known topics:\n";
    for (const auto& t : topics::table) std::cerr << "  " << t.name << "\n";
  }
  return spec;
}

// A reader that matches any writer of the topic: best effort (logging) for everything but
// latched topics, which need a transient-local reader to get the last value.
std::string reader_profile(const topics::TopicSpec& spec)
{
  return std::strcmp(spec.profile, "latched") == 0 ? "latched" : "logging";
}

bool deadline_passed(std::chrono::steady_clock::time_point start, double timeout_s)
{
  return timeout_s > 0 && std::chrono::steady_clock::now() - start > std::chrono::duration<double>(timeout_s);
}

int cmd_echo(const Options& o)
{
  const auto* spec = lookup(o.topic);
  if (!spec) return 2;
  const auto& type = *nao::reflect::find_type(spec->type);
  runtime::Participant p(o.participant);
  std::atomic<long> n{0};
  std::mutex out_mu;
  runtime::AnySubscription sub(
      p, spec->name, type, reader_profile(*spec),
      [&](const void* s, const eprosima::fastdds::dds::SampleInfo&) {
        if (o.count > 0 && n >= o.count) return;
        std::string line;
        type.to_json(s, line, o.full ? SIZE_MAX : 64);
        std::lock_guard lock(out_mu);
        std::cout << line << std::endl;
        ++n;
      },
      o.all_robots ? "*" : "");
  const auto start = std::chrono::steady_clock::now();
  while (!g_stop && !(o.count > 0 && n >= o.count) && !deadline_passed(start, o.timeout_s)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return n > 0 || o.timeout_s == 0 ? 0 : 1;
}

int cmd_hz(const Options& o)
{
  const auto* spec = lookup(o.topic);
  if (!spec) return 2;
  const auto& type = *nao::reflect::find_type(spec->type);
  runtime::Participant p(o.participant);
  std::atomic<uint64_t> n{0};
  runtime::AnySubscription sub(
      p, spec->name, type, reader_profile(*spec), [&](const void*, const eprosima::fastdds::dds::SampleInfo&) { ++n; },
      o.all_robots ? "*" : "");
  const auto start = std::chrono::steady_clock::now();
  auto window_start = start;
  uint64_t last = 0;
  while (!g_stop && !deadline_passed(start, o.timeout_s)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    const auto now = std::chrono::steady_clock::now();
    const double dt = std::chrono::duration<double>(now - window_start).count();
    if (dt >= o.window_s) {
      const uint64_t c = n.load();
      std::cout << "{\"topic\":\"" << spec->name << "\",\"rate_hz\":" << (c - last) / dt << ",\"count\":" << c
                << ",\"window_s\":" << dt << "}" << std::endl;
      last = c;
      window_start = now;
    }
  }
  return 0;
}

int cmd_pub(const Options& o)
{
  if (o.topic != "all" && !lookup(o.topic)) return 2;
  // The pattern publisher is a node: run it on a host, parameters given here.
  runtime::NodeRegistry registry;
  registry.add<topic_tool::TopicPubNode>("topic_pub");
  auto params = runtime::Params::from_string("topics: [" + o.topic + "]\nseed: " + std::to_string(o.seed) +
                                                 "\nrate_hz: " + std::to_string(o.rate_hz) +
                                                 "\ncount: " + std::to_string(o.count) + "\n",
                                             "naostack-topic pub");
  runtime::Participant p(o.participant);
  runtime::NodeContext ctx{p, params, "topic_pub", false};  // a tool: no nao/service_status
  topic_tool::TopicPubNode node(ctx);
  const auto start = std::chrono::steady_clock::now();
  const double run_s = o.count > 0 ? o.count / o.rate_hz + 0.5 : 0;
  while (!g_stop && !(run_s > 0 && deadline_passed(start, run_s)) && !deadline_passed(start, o.timeout_s)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  node.shutdown();
  return 0;
}

}  // namespace

int main(int argc, char** argv)
{
  Options o;
  o.participant.name = "naostack-topic";
  std::vector<std::string> positional;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << "naostack-topic: " << a << " needs a value\n";
        std::exit(2);
      }
      return argv[++i];
    };
    try {
      if (a == "--help" || a == "-h") {
        std::cout << kUsage;
        return 0;
      } else if (a == "--robot") {
        o.participant.robot = value();
      } else if (a == "--all-robots") {
        o.all_robots = true;
      } else if (a == "--domain") {
        o.participant.domain = std::stoi(value());
      } else if (a == "--profile") {
        o.participant.profile = value();
      } else if (a == "--config-dir") {
        o.participant.config_dir = value();
      } else if (a == "--count") {
        o.count = std::stol(value());
      } else if (a == "--timeout") {
        o.timeout_s = std::stod(value());
      } else if (a == "--full") {
        o.full = true;
      } else if (a == "--window") {
        o.window_s = std::stod(value());
      } else if (a == "--rate") {
        o.rate_hz = std::stod(value());
      } else if (a == "--seed") {
        o.seed = static_cast<uint32_t>(std::stoul(value()));
      } else if (!a.empty() && a[0] == '-') {
        return fail("unknown option " + a + " (see --help)");
      } else {
        positional.push_back(a);
      }
    } catch (const std::exception&) {
      return fail("bad value for " + a);
    }
  }
  if (positional.empty()) {
    std::cerr << kUsage;
    return 2;
  }
  o.command = positional[0];
  if (positional.size() > 1) o.topic = positional[1];
  if (o.window_s <= 0 || o.rate_hz <= 0) return fail("--window and --rate must be positive");
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  try {
    if (o.command == "list") {
      for (const auto& t : topics::table) {
        std::cout << "{\"topic\":\"" << t.name << "\",\"type\":\"" << t.type << "\",\"profile\":\"" << t.profile
                  << "\",\"what\":\"" << t.what << "\"}\n";
      }
      return 0;
    }
    if (o.command == "types") {
      for (const auto& t : nao::reflect::types()) std::cout << t.name << (t.has_header ? "" : " (part type)") << "\n";
      return 0;
    }
    if (o.topic.empty()) return fail(o.command + " needs a topic (naostack-topic list shows them)");
    if (o.command == "echo") return cmd_echo(o);
    if (o.command == "hz") return cmd_hz(o);
    if (o.command == "pub") return cmd_pub(o);
    return fail("unknown command '" + o.command + "' (see --help)");
  } catch (const std::exception& e) {
    return fail(e.what());
  }
}
