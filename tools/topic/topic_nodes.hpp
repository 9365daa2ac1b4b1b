// Two generic nodes over every topic type: topic_pub publishes deterministic pattern samples,
// topic_check receives them and checks every field against the same pattern. Together they
// show, end to end, that each IDL type crosses DDS intact (separately or composed), and they
// are the engine behind `naostack-topic pub`.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "services/runtime/any_endpoint.hpp"
#include "services/runtime/node.hpp"

namespace naostack::topic_tool {

// The topics a `topics` parameter names: a list of names, or ["all"] for the whole table.
std::vector<const topics::TopicSpec*> resolve_topics(const std::vector<std::string>& names);

// topic_pub's parameters (config/topic_pub.yaml); keys, limits and meaning: pub_table().
struct TopicPubParams {
  std::vector<std::string> topics;  // names, or ["all"]
  uint32_t seed;
  double rate_hz;
  int64_t count;  // rounds; 0: until stopped
};
const runtime::ParamTable<TopicPubParams>& pub_table();

class TopicPubNode : public runtime::Node {
public:
  explicit TopicPubNode(runtime::NodeContext& ctx);

private:
  void tick();
  struct Out {
    const topics::TopicSpec* spec;
    runtime::AnyPublication* pub;
    std::unique_ptr<void, void (*)(void*)> sample;
  };
  TopicPubParams p_;
  std::vector<Out> outs_;
  int64_t sent_ = 0;
};

// Per topic: samples received, how many matched the pattern, and the first mismatch.
struct CheckResult {
  uint64_t received = 0;
  uint64_t matched = 0;
  std::string first_mismatch;
};

// topic_check's parameters (config/topic_check.yaml); keys, limits and meaning: check_table().
struct TopicCheckParams {
  std::vector<std::string> topics;  // names, or ["all"]
  uint32_t seed;                    // the publisher's
  std::string report_file;          // empty: none
};
const runtime::ParamTable<TopicCheckParams>& check_table();

class TopicCheckNode : public runtime::Node {
public:
  explicit TopicCheckNode(runtime::NodeContext& ctx);
  ~TopicCheckNode() override;
  std::map<std::string, CheckResult> results();
  std::string report_json();

private:
  void on_sample(const topics::TopicSpec& spec, const void* sample);
  void write_report();
  void on_shutdown() override;
  TopicCheckParams p_;
  std::mutex results_mu_;
  std::map<std::string, CheckResult> results_;
  std::map<std::string, std::unique_ptr<void, void (*)(void*)>> expected_;
};

}  // namespace naostack::topic_tool
