#include "deploy/launcher_dds.hpp"

#include <sys/eventfd.h>
#include <unistd.h>

#include "services/runtime/any_endpoint.hpp"

namespace naostack::deploy {

using namespace naostack::runtime;

LauncherDds::LauncherDds(const ParticipantOptions& options, const std::set<std::string>& ready_topics)
{
  wake_fd_ = ::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  participant_ = std::make_unique<Participant>(options);
  status_sub_ = std::make_unique<Subscription<nao::ServiceStatus>>(
      *participant_, topics::service_status, topics::service_status.profile, status_counter_, node_mu_,
      [this](const nao::ServiceStatus& s, const eprosima::fastdds::dds::SampleInfo&) {
        ReadyEvent e;
        e.status = true;
        e.service = s.service();
        e.pid = s.pid();
        e.stamp_ns = now_ns();
        push(std::move(e));
      },
      "");
  for (const auto& t : ready_topics) {
    const auto* spec = topics::find(t);
    if (!spec) throw StackError("ready_topic " + t + " is not in the topic table (services/runtime/topics.hpp)");
    const auto* type = nao::reflect::find_type(spec->type);
    if (!type) throw StackError("ready_topic " + t + ": type " + spec->type + " unknown");
    topic_counters_.push_back(std::make_unique<TopicCounter>());
    auto sub = std::make_shared<AnySubscription>(
        *participant_, t, *type, spec->profile,
        [this, t](const void*, const eprosima::fastdds::dds::SampleInfo&) {
          ReadyEvent e;
          e.status = false;
          e.topic = t;
          e.stamp_ns = now_ns();
          push(std::move(e));
        },
        "", &node_mu_, topic_counters_.back().get());
    topic_subs_.push_back(sub);
  }
  pub_ = std::make_unique<Publication<nao::LauncherStatus>>(*participant_, topics::launcher_status,
                                                            topics::launcher_status.profile, out_counter_);
}

LauncherDds::~LauncherDds()
{
  status_sub_.reset();
  topic_subs_.clear();
  pub_.reset();
  participant_.reset();
  if (wake_fd_ >= 0) ::close(wake_fd_);
}

void LauncherDds::push(ReadyEvent e)
{
  {
    std::lock_guard lock(mu_);
    // A topic at 30 Hz must not pile up: one pending event per topic is enough.
    if (!e.status) {
      for (const auto& q : events_) {
        if (!q.status && q.topic == e.topic) return;
      }
    }
    events_.push_back(std::move(e));
  }
  const uint64_t one = 1;
  (void)!::write(wake_fd_, &one, sizeof one);
}

std::vector<ReadyEvent> LauncherDds::take()
{
  uint64_t v;
  (void)!::read(wake_fd_, &v, sizeof v);
  std::lock_guard lock(mu_);
  std::vector<ReadyEvent> out;
  out.swap(events_);
  return out;
}

void LauncherDds::publish(const std::string& stack, const std::vector<ProcessInfo>& procs, bool all_ready,
                          double all_ready_s)
{
  msg_.robot(participant_->robot());
  msg_.stack(stack.substr(0, 32));
  msg_.all_ready(all_ready);
  msg_.all_ready_s(static_cast<float>(all_ready_s));
  msg_.processes().clear();
  for (const auto& p : procs) {
    if (msg_.processes().size() >= 32) break;
    nao::ProcessStatus s;
    s.name(p.name.substr(0, 32));
    s.nodes(p.nodes.substr(0, 128));
    s.pid(static_cast<uint32_t>(p.pid));
    s.state(static_cast<uint8_t>(p.state));
    s.restarts(p.restarts);
    s.last_exit(p.last_exit);
    s.uptime_s(static_cast<float>(p.uptime_s));
    s.ready_s(static_cast<float>(p.ready_s));
    msg_.processes().push_back(s);
  }
  msg_.header().stamp_ns(0);
  pub_->publish(msg_);
}

}  // namespace naostack::deploy
