#include "tools/topic/topic_nodes.hpp"

#include <fstream>
#include <stdexcept>

namespace naostack::topic_tool {

std::vector<const topics::TopicSpec*> resolve_topics(const std::vector<std::string>& names)
{
  std::vector<const topics::TopicSpec*> out;
  for (const auto& n : names) {
    if (n == "all") {
      for (const auto& t : topics::table) out.push_back(&t);
      continue;
    }
    const auto* spec = topics::find(n);
    if (!spec) throw std::runtime_error("unknown topic '" + n + "' (naostack-topic list shows them)");
    out.push_back(spec);
  }
  return out;
}

namespace {
const nao::reflect::TypeInfo& type_of(const topics::TopicSpec& spec)
{
  const auto* info = nao::reflect::find_type(spec.type);
  if (!info) throw std::runtime_error(std::string("no type ") + spec.type + " for " + spec.name);
  return *info;
}
}  // namespace

const runtime::ParamTable<TopicPubParams>& pub_table()
{
  static const auto t =
      runtime::ParamTable<TopicPubParams>()
          .texts("topics", &TopicPubParams::topics, 1, 100, "topic names of services/runtime/topics.hpp, or \"all\"")
          .number("seed", &TopicPubParams::seed, runtime::any_number(), "",
                  "pattern seed; topic_check must use the same")
          .number("rate_hz", &TopicPubParams::rate_hz, runtime::Limits{0, 10000, true, false}, "Hz",
                  "rounds per second, one sample per topic each round")
          .number("count", &TopicPubParams::count, runtime::at_least(0), "rounds",
                  "rounds to publish; 0: until stopped");
  return t;
}

const runtime::ParamTable<TopicCheckParams>& check_table()
{
  static const auto t =
      runtime::ParamTable<TopicCheckParams>()
          .texts("topics", &TopicCheckParams::topics, 1, 100, "topic names, or \"all\"")
          .number("seed", &TopicCheckParams::seed, runtime::any_number(), "", "pattern seed of the publisher")
          .text("report_file", &TopicCheckParams::report_file, {},
                "JSON report written 5x per second and at shutdown; empty: none");
  return t;
}

TopicPubNode::TopicPubNode(runtime::NodeContext& ctx) : Node(ctx), p_(declare(pub_table()))
{
  for (const auto* spec : resolve_topics(p_.topics)) {
    const auto& type = type_of(*spec);
    Out o{spec, &publish_any(spec->name, type), {type.create(), type.destroy}};
    type.fill(o.sample.get(), p_.seed);
    outs_.push_back(std::move(o));
  }
  every(
      std::chrono::nanoseconds(static_cast<int64_t>(1e9 / p_.rate_hz)), [this] { tick(); },
      "one pattern sample on every topic");
}

void TopicPubNode::tick()
{
  if (p_.count > 0 && sent_ >= p_.count) return;
  ++sent_;
  for (auto& o : outs_) {
    // Stamp 0: the publication stamps it now, so receivers can measure latency.
    if (o.pub->type().set_header) o.pub->type().set_header(o.sample.get(), 0, 0);
    o.pub->publish(o.sample.get());
  }
}

TopicCheckNode::TopicCheckNode(runtime::NodeContext& ctx) : Node(ctx), p_(declare(check_table()))
{
  for (const auto* spec : resolve_topics(p_.topics)) {
    const auto& type = type_of(*spec);
    std::unique_ptr<void, void (*)(void*)> expected(type.create(), type.destroy);
    type.fill(expected.get(), p_.seed);
    expected_.emplace(spec->name, std::move(expected));
    results_[spec->name];
    subscribe_any(spec->name, type, [this, spec](const void* s, const auto&) { on_sample(*spec, s); });
  }
  if (!p_.report_file.empty()) {
    every(
        std::chrono::milliseconds(200), [this] { write_report(); }, "the JSON report to report_file");
  }
}

TopicCheckNode::~TopicCheckNode()
{
  shutdown();
}

void TopicCheckNode::on_shutdown()
{
  write_report();
}

void TopicCheckNode::on_sample(const topics::TopicSpec& spec, const void* sample)
{
  const auto& type = type_of(spec);
  void* expected = expected_.at(spec.name).get();
  // The header is the publisher's (stamp, seq); everything else must be the pattern.
  if (type.get_header) {
    uint64_t stamp = 0;
    uint32_t seq = 0;
    type.get_header(sample, stamp, seq);
    type.set_header(expected, stamp, seq);
  }
  const bool ok = type.equal(sample, expected);
  std::lock_guard lock(results_mu_);
  auto& r = results_[spec.name];
  r.received++;
  if (ok) {
    r.matched++;
  } else if (r.first_mismatch.empty()) {
    std::string got;
    type.to_json(sample, got, 16);
    r.first_mismatch = got.substr(0, 2000);
  }
}

std::map<std::string, CheckResult> TopicCheckNode::results()
{
  std::lock_guard lock(results_mu_);
  return results_;
}

std::string TopicCheckNode::report_json()
{
  std::lock_guard lock(results_mu_);
  std::string o = "{";
  bool first = true;
  for (const auto& [topic, r] : results_) {
    if (!first) o += ",";
    first = false;
    o += "\"" + topic + "\":{\"received\":" + std::to_string(r.received) + ",\"matched\":" + std::to_string(r.matched) +
         ",\"mismatch\":" + std::to_string(r.received - r.matched) + "}";
  }
  return o + "}";
}

void TopicCheckNode::write_report()
{
  if (p_.report_file.empty() || describing()) return;
  const std::string tmp = p_.report_file + ".tmp";
  {
    std::ofstream out(tmp);
    out << report_json() << "\n";
  }
  std::rename(tmp.c_str(), p_.report_file.c_str());
}

}  // namespace naostack::topic_tool
