// naostack-cyclone-peer: a Cyclone DDS participant speaking naostack's topics, built from the
// same idl/nao.idl with idlc. The interop tests run it against real naostack processes.
//   read  --topics T[,T..]|all [--seed N] [--min M] [--timeout S]
//         receive; exit 0 once every topic has M samples equal to the pattern of seed N
//   write --topics T[,T..]|all [--seed N] [--rate HZ] [--duration S]
//         publish pattern samples
//   joint --joint I --position RAD [--stiffness S] [--rate HZ] [--duration S]
//         publish nao/joint_command (control profile): joint I at RAD, every other joint at 0,
//         all at stiffness S; drives a naostack hal_nao from Cyclone
//   dump  --topic T [--count N] [--timeout S]
//         print received samples as JSON lines {"topic":..,"sample":{..}}
// Common: --robot NAME (partition; default $NAOSTACK_ROBOT), --domain N ($NAOSTACK_DOMAIN),
// --qos FILE (default $NAOSTACK_CONFIG_DIR/qos/naostack.xml). Cyclone's own configuration comes
// from CYCLONEDDS_URI (config/qos/cyclone-loopback.xml in tests).
#include <dds/dds.h>

#include <chrono>
#include <cstring>
#include <iostream>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "cyclone/nao_reflect_c.h"
#include "services/runtime/clock.hpp"
#include "services/runtime/topics.hpp"
#include "test/interop/cyclone/cyclone_qos.hpp"

namespace {

using naostack::interop::qos_from_profile;

struct Options {
  std::string mode;
  std::vector<std::string> topics;
  std::string robot;
  int domain = 0;
  std::string qos_file;
  uint32_t seed = 1;
  long min = 3;
  double timeout_s = 20;
  double rate_hz = 10;
  double duration_s = 10;
  long count = 1;
  int joint = 0;
  float position = 0;
  float stiffness = 0.8f;
};

std::vector<std::string> split(const std::string& s)
{
  std::vector<std::string> out;
  size_t pos = 0;
  while (pos <= s.size()) {
    const size_t c = s.find(',', pos);
    const std::string t = s.substr(pos, c == std::string::npos ? std::string::npos : c - pos);
    if (!t.empty()) out.push_back(t);
    if (c == std::string::npos) break;
    pos = c + 1;
  }
  return out;
}

std::vector<const naostack::topics::TopicSpec*> resolve(const std::vector<std::string>& names)
{
  std::vector<const naostack::topics::TopicSpec*> out;
  for (const auto& n : names) {
    if (n == "all") {
      for (const auto& t : naostack::topics::table) out.push_back(&t);
    } else if (const auto* t = naostack::topics::find(n)) {
      out.push_back(t);
    } else {
      throw std::runtime_error("unknown topic " + n);
    }
  }
  return out;
}

// A reader for a latched topic must be transient local to get the last value; the others read
// best effort like naostack's logger, which matches every writer.
std::string reader_profile(const naostack::topics::TopicSpec& t)
{
  return std::strcmp(t.profile, "latched") == 0 ? "latched" : t.profile;
}

struct Endpoint {
  const naostack::topics::TopicSpec* spec;
  const nao_c_type_info* type;
  dds_entity_t topic;
  dds_entity_t entity;
  void* sample;  // pattern (write) or expected pattern (read)
  long received = 0;
  long matched = 0;
};

dds_entity_t make_topic(dds_entity_t participant, const Endpoint& e)
{
  const dds_entity_t t = dds_create_topic(participant, e.type->descriptor, e.spec->name, nullptr, nullptr);
  if (t < 0) throw std::runtime_error(std::string("dds_create_topic ") + e.spec->name + ": " + dds_strretcode(t));
  return t;
}

int run_joint(const Options& o)
{
  if (o.joint < 0 || o.joint >= 25) throw std::runtime_error("--joint must be 0..24 (LoLA joint order)");
  const dds_entity_t participant = dds_create_participant(static_cast<dds_domainid_t>(o.domain), nullptr, nullptr);
  if (participant < 0) throw std::runtime_error(std::string("dds_create_participant: ") + dds_strretcode(participant));
  const auto* spec = naostack::topics::find(naostack::topics::joint_command.name);
  const dds_entity_t topic = dds_create_topic(participant, &nao_JointCommand_desc, spec->name, nullptr, nullptr);
  dds_qos_t* qos = qos_from_profile(o.qos_file, spec->profile, true, o.robot);
  const dds_entity_t writer = dds_create_writer(participant, topic, qos, nullptr);
  dds_delete_qos(qos);
  if (writer < 0) throw std::runtime_error(std::string("joint command writer: ") + dds_strretcode(writer));
  nao_JointCommand cmd;
  std::memset(&cmd, 0, sizeof cmd);
  for (int i = 0; i < 25; ++i) cmd.stiffness[i] = o.stiffness;
  cmd.position_rad[o.joint] = o.position;
  const auto start = std::chrono::steady_clock::now();
  uint32_t seq = 0;
  while (std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() < o.duration_s) {
    cmd.header.seq = ++seq;
    cmd.header.stamp_ns = naostack::runtime::now_ns();
    dds_write(writer, &cmd);
    std::this_thread::sleep_for(std::chrono::duration<double>(1.0 / o.rate_hz));
  }
  dds_delete(participant);
  return 0;
}

int run(const Options& o)
{
  if (o.mode == "joint") return run_joint(o);
  const dds_entity_t participant = dds_create_participant(static_cast<dds_domainid_t>(o.domain), nullptr, nullptr);
  if (participant < 0) throw std::runtime_error(std::string("dds_create_participant: ") + dds_strretcode(participant));
  std::vector<Endpoint> eps;
  for (const auto* spec : resolve(o.topics)) {
    Endpoint e{spec, nao_c_find_type(spec->type), 0, 0, nullptr};
    if (!e.type) throw std::runtime_error(std::string("no C type ") + spec->type);
    e.topic = make_topic(participant, e);
    e.sample = dds_alloc(e.type->size);
    std::memset(e.sample, 0, e.type->size);
    e.type->fill(e.sample, o.seed);
    const bool writer = o.mode == "write";
    dds_qos_t* qos = qos_from_profile(o.qos_file, writer ? spec->profile : reader_profile(*spec), writer, o.robot);
    e.entity = writer ? dds_create_writer(participant, e.topic, qos, nullptr)
                      : dds_create_reader(participant, e.topic, qos, nullptr);
    dds_delete_qos(qos);
    if (e.entity < 0) throw std::runtime_error(std::string("endpoint ") + spec->name + ": " + dds_strretcode(e.entity));
    eps.push_back(e);
  }
  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  int rc = 0;
  if (o.mode == "write") {
    uint32_t seq = 0;
    while (elapsed() < o.duration_s) {
      ++seq;
      for (auto& e : eps) {
        if (e.type->header) {
          e.type->header(e.sample)->seq = seq;
          e.type->header(e.sample)->stamp_ns = naostack::runtime::now_ns();
        }
        dds_write(e.entity, e.sample);
      }
      std::this_thread::sleep_for(std::chrono::duration<double>(1.0 / o.rate_hz));
    }
  } else {
    bool done = false;
    while (!done && elapsed() < o.timeout_s) {
      done = true;
      for (auto& e : eps) {
        void* samples[8] = {};
        dds_sample_info_t infos[8];
        const int n = dds_take(e.entity, samples, infos, 8, 8);
        for (int i = 0; i < n; ++i) {
          if (!infos[i].valid_data) continue;
          e.received++;
          if (o.mode == "dump") {
            static std::vector<char> buf(1 << 20);
            e.type->to_json(samples[i], buf.data(), buf.size(), 64);
            std::cout << "{\"topic\":\"" << e.spec->name << "\",\"sample\":" << buf.data() << "}" << std::endl;
            continue;
          }
          if (e.type->header) *e.type->header(e.sample) = *e.type->header(samples[i]);
          if (e.type->equal(samples[i], e.sample)) e.matched++;
        }
        if (n > 0) dds_return_loan(e.entity, samples, n);
        if (o.mode == "dump" ? e.received < o.count : e.matched < o.min) done = false;
      }
      if (!done) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    std::cout << "{";
    for (size_t i = 0; i < eps.size(); ++i) {
      std::cout << (i ? "," : "") << "\"" << eps[i].spec->name << "\":{\"received\":" << eps[i].received
                << ",\"matched\":" << eps[i].matched << "}";
    }
    std::cout << "}" << std::endl;
    rc = done ? 0 : 1;
  }
  for (auto& e : eps) dds_sample_free(e.sample, e.type->descriptor, DDS_FREE_ALL);
  dds_delete(participant);
  return rc;
}

}  // namespace

int main(int argc, char** argv)
{
  Options o;
  if (const char* r = std::getenv("NAOSTACK_ROBOT")) o.robot = r;
  if (const char* d = std::getenv("NAOSTACK_DOMAIN")) o.domain = std::atoi(d);
  if (const char* c = std::getenv("NAOSTACK_CONFIG_DIR")) o.qos_file = std::string(c) + "/qos/naostack.xml";
  if (argc < 2) {
    std::cerr << "usage: naostack-cyclone-peer read|write|joint|dump [options] (see the source header)\n";
    return 2;
  }
  o.mode = argv[1];
  try {
    for (int i = 2; i < argc; ++i) {
      const std::string a = argv[i];
      auto v = [&]() -> std::string {
        if (i + 1 >= argc) throw std::runtime_error(a + " needs a value");
        return argv[++i];
      };
      if (a == "--topics" || a == "--topic")
        o.topics = split(v());
      else if (a == "--robot")
        o.robot = v();
      else if (a == "--domain")
        o.domain = std::stoi(v());
      else if (a == "--qos")
        o.qos_file = v();
      else if (a == "--seed")
        o.seed = static_cast<uint32_t>(std::stoul(v()));
      else if (a == "--min")
        o.min = std::stol(v());
      else if (a == "--timeout")
        o.timeout_s = std::stod(v());
      else if (a == "--rate")
        o.rate_hz = std::stod(v());
      else if (a == "--duration")
        o.duration_s = std::stod(v());
      else if (a == "--count")
        o.count = std::stol(v());
      else if (a == "--joint")
        o.joint = std::stoi(v());
      else if (a == "--position")
        o.position = std::stof(v());
      else if (a == "--stiffness")
        o.stiffness = std::stof(v());
      else
        throw std::runtime_error("unknown option " + a);
    }
    if (o.mode != "read" && o.mode != "write" && o.mode != "dump" && o.mode != "joint") {
      throw std::runtime_error("unknown mode " + o.mode);
    }
    if (o.topics.empty() && o.mode != "joint") throw std::runtime_error("--topics is required");
    if (o.robot.empty()) o.robot = "nao";
    return run(o);
  } catch (const std::exception& e) {
    std::cerr << "naostack-cyclone-peer: " << e.what() << "\n";
    return 2;
  }
}
