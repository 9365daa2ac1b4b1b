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

TopicPubNode::TopicPubNode(runtime::NodeContext& ctx)
    : Node(ctx), seed_(param<uint32_t>("seed")), count_(param<int64_t>("count"))
{
  const auto rate = param<double>("rate_hz");
  if (rate <= 0 || rate > 10000) {
    throw runtime::ParamError(params().origin(), "rate_hz", "must be in (0, 10000]");
  }
  for (const auto* spec : resolve_topics(param<std::vector<std::string>>("topics"))) {
    const auto& type = type_of(*spec);
    Out o{spec, &publish_any(spec->name, type), {type.create(), type.destroy}};
    type.fill(o.sample.get(), seed_);
    outs_.push_back(std::move(o));
  }
  every(std::chrono::nanoseconds(static_cast<int64_t>(1e9 / rate)), [this] { tick(); });
}

void TopicPubNode::tick()
{
  if (count_ > 0 && sent_ >= count_) return;
  ++sent_;
  for (auto& o : outs_) {
    // Stamp 0: the publication stamps it now, so receivers can measure latency.
    if (o.pub->type().set_header) o.pub->type().set_header(o.sample.get(), 0, 0);
    o.pub->publish(o.sample.get());
  }
}

TopicCheckNode::TopicCheckNode(runtime::NodeContext& ctx)
    : Node(ctx), seed_(param<uint32_t>("seed")), report_file_(param<std::string>("report_file"))
{
  for (const auto* spec : resolve_topics(param<std::vector<std::string>>("topics"))) {
    const auto& type = type_of(*spec);
    std::unique_ptr<void, void (*)(void*)> expected(type.create(), type.destroy);
    type.fill(expected.get(), seed_);
    expected_.emplace(spec->name, std::move(expected));
    results_[spec->name];
    subscribe_any(spec->name, type, [this, spec](const void* s, const auto&) { on_sample(*spec, s); });
  }
  if (!report_file_.empty()) every(std::chrono::milliseconds(200), [this] { write_report(); });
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
  if (report_file_.empty()) return;
  const std::string tmp = report_file_ + ".tmp";
  {
    std::ofstream out(tmp);
    out << report_json() << "\n";
  }
  std::rename(tmp.c_str(), report_file_.c_str());
}

}  // namespace naostack::topic_tool
