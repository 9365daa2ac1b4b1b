#include "services/runtime/node.hpp"

#include <unistd.h>

#include "services/runtime/any_endpoint.hpp"

namespace naostack::runtime {

struct Node::Timer {
  std::chrono::nanoseconds period;
  std::function<void()> fn;
  std::thread thread;
};

Node::Node(NodeContext& ctx)
    : participant_(ctx.participant), params_(ctx.params), name_(ctx.node_name), describe_only_(ctx.describe_only),
      diagnostics_(ctx.node_name)
{
  description_.node = name_;
  if (ctx.publish_status) {
    status_counter_ = std::make_unique<TopicCounter>();
    status_counter_->topic = topics::service_status;
    status_counter_->output = true;
    status_pub_ =
        std::make_unique<Publication<nao::ServiceStatus>>(participant_, topics::service_status, "", *status_counter_);
    record_output(topics::service_status.name, topics::service_status.type_name, topics::service_status.profile);
    // 1 Hz, but the first one after 250 ms: the launcher counts a node ready at its first status.
    every(
        std::chrono::milliseconds(250),
        [this, tick = 0]() mutable {
          if (tick++ % 4 == 0) publish_status();
        },
        "nao/service_status at 1 Hz (first after 0.25 s)");
  }
}

void Node::record_input(const std::string& topic, const std::string& type, const std::string& profile,
                        const std::string& partition)
{
  description_.inputs.push_back({topic, type, profile, partition});
}

void Node::record_output(const std::string& topic, const std::string& type, const std::string& profile)
{
  description_.outputs.push_back({topic, type, profile, ""});
}

Node::~Node()
{
  shutdown();
}

void Node::shutdown()
{
  {
    std::lock_guard lock(timers_mu_);
    if (stopping_) return;
    stopping_ = true;
  }
  on_shutdown();
  timers_cv_.notify_all();
  for (auto& t : timers_) {
    if (t->thread.joinable()) t->thread.join();
  }
  // Inputs first: once every one is closed no handler runs (a running one is waited for) and
  // none starts, so none can write on an output deleted below. Deleting an output under a
  // running handler was the abort at shutdown (issue 20): freed memory locked as a mutex.
  for (auto& r : readers_) r->close();
  readers_.clear();
  writers_.clear();
  status_pub_.reset();
}

void Node::follow_identity(std::function<void()> changed)
{
  subscribe(topics::identity, [this, changed = std::move(changed)](const nao::Identity& m) {
    identity_.team_number = m.team_number();
    identity_.player_number = m.player_number();
    identity_.goalkeeper = m.goalkeeper();
    identity_.revision = m.revision();
    identity_.source = m.source();
    if (changed) changed();
  });
}

void Node::every(std::chrono::nanoseconds period, std::function<void()> fn, const std::string& what)
{
  description_.timers.push_back({std::chrono::duration<double>(period).count(), what});
  if (describe_only_) return;  // recorded, never run
  auto t = std::make_unique<Timer>();
  t->period = period;
  t->fn = std::move(fn);
  Timer* raw = t.get();
  raw->thread = std::thread([this, raw] {
    auto next = std::chrono::steady_clock::now() + raw->period;
    std::unique_lock lock(timers_mu_);
    while (!stopping_) {
      if (timers_cv_.wait_until(lock, next, [this] { return stopping_; })) break;
      lock.unlock();
      {
        std::lock_guard node_lock(mutex_);
        raw->fn();
      }
      lock.lock();
      next += raw->period;
      const auto now = std::chrono::steady_clock::now();
      if (next < now) next = now + raw->period;  // never catch up in a burst after a stall
    }
  });
  std::lock_guard lock(timers_mu_);
  timers_.push_back(std::move(t));
}

std::string Node::profile_for(const std::string& topic, const std::string& profile) const
{
  if (!profile.empty()) return profile;
  if (const auto* spec = topics::find(topic)) return spec->profile;
  throw std::runtime_error("node " + name_ + ": topic " + topic + " is not in the topic table; name its QoS profile");
}

TopicCounter& Node::counter(const std::string& topic, bool output)
{
  std::lock_guard lock(counters_mu_);
  auto c = std::make_unique<TopicCounter>();
  c->topic = topic;
  c->output = output;
  counters_.push_back(std::move(c));
  return *counters_.back();
}

AnyPublication& Node::publish_any(const std::string& topic, const nao::reflect::TypeInfo& type,
                                  const std::string& profile)
{
  const std::string prof = profile_for(topic, profile);
  auto pub = std::make_shared<AnyPublication>(participant_, topic, type, prof, &counter(topic, true));
  auto& ref = *pub;
  writers_.push_back(pub);
  record_output(topic, type.name, prof);
  return ref;
}

AnySubscription& Node::subscribe_any(
    const std::string& topic, const nao::reflect::TypeInfo& type,
    std::function<void(const void*, const eprosima::fastdds::dds::SampleInfo&)> handler, const std::string& profile,
    const std::string& partition)
{
  const std::string prof = profile_for(topic, profile);
  auto sub = std::make_shared<AnySubscription>(participant_, topic, type, prof, std::move(handler), partition, &mutex_,
                                               &counter(topic, false));
  auto& ref = *sub;
  readers_.push_back(sub);
  record_input(topic, type.name, prof, partition);
  return ref;
}

nao::ServiceStatus Node::status()
{
  nao::ServiceStatus s;
  const uint64_t now = now_ns();
  const double dt = last_status_ns_ ? (now - last_status_ns_) * 1e-9 : (now - start_ns_) * 1e-9;
  last_status_ns_ = now;
  s.robot(robot());
  s.service(name_);
  s.pid(static_cast<uint32_t>(getpid()));
  s.uptime_s(static_cast<float>((now - start_ns_) * 1e-9));
  std::lock_guard lock(counters_mu_);
  for (auto& c : counters_) {
    if (s.topics().size() >= 32) break;
    nao::TopicStats t;
    t.topic(c->topic);
    t.output(c->output);
    const uint64_t count = c->count.load();
    const uint64_t hsum = c->handler_ns_sum.load();
    const uint64_t n = count - c->last_count;
    t.count(count);
    t.rate_hz(dt > 0 ? static_cast<float>(n / dt) : 0.f);
    t.handler_mean_us(n ? static_cast<float>((hsum - c->last_handler_ns_sum) / 1e3 / n) : 0.f);
    t.handler_max_us(static_cast<float>(c->handler_ns_max.exchange(0) / 1e3));
    c->last_count = count;
    c->last_handler_ns_sum = hsum;
    s.topics().push_back(t);
  }
  s.incompatible_qos(static_cast<uint32_t>(participant_.events().incompatible_qos.load()));
  s.deserialize_errors(static_cast<uint32_t>(participant_.events().deserialize_errors.load()));
  return s;
}

void Node::publish_status()
{
  auto s = status();
  status_pub_->publish(s);
}

}  // namespace naostack::runtime
