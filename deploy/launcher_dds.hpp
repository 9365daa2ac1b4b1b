// The launcher's DDS side: watches nao/service_status (and the topics some process names as
// its readiness signal) and publishes nao/launcher_status at 1 Hz. Events are queued for the
// supervisor's single-threaded loop; an eventfd wakes it.
#pragma once

#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include "deploy/supervisor.hpp"
#include "nao.h"
#include "services/runtime/node.hpp"

namespace naostack::deploy {

struct ReadyEvent {
  bool status = true;  // true: service_status (service, pid); false: a sample on `topic`
  std::string service;
  uint32_t pid = 0;
  std::string topic;
  uint64_t stamp_ns = 0;
};

class LauncherDds {
public:
  LauncherDds(const naostack::runtime::ParticipantOptions& options, const std::set<std::string>& ready_topics);
  ~LauncherDds();
  int wake_fd() const { return wake_fd_; }
  std::vector<ReadyEvent> take();
  void publish(const std::string& stack, const std::vector<ProcessInfo>& procs, bool all_ready, double all_ready_s);
  naostack::runtime::Participant& participant() { return *participant_; }

private:
  void push(ReadyEvent e);
  std::unique_ptr<naostack::runtime::Participant> participant_;
  std::mutex node_mu_;
  naostack::runtime::TopicCounter status_counter_, out_counter_;
  std::vector<std::unique_ptr<naostack::runtime::TopicCounter>> topic_counters_;
  std::unique_ptr<naostack::runtime::Subscription<nao::ServiceStatus>> status_sub_;
  std::vector<std::shared_ptr<void>> topic_subs_;
  std::unique_ptr<naostack::runtime::Publication<nao::LauncherStatus>> pub_;
  std::mutex mu_;
  std::vector<ReadyEvent> events_;
  int wake_fd_ = -1;
  nao::LauncherStatus msg_;
};

}  // namespace naostack::deploy
