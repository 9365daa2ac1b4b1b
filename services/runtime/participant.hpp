// One DDS participant per process, always created from a named profile of config/qos/naostack.xml
// (never with default settings: those multicast out of the machine, DESIGN.md §7).
#pragma once

#include <atomic>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>

#include "services/runtime/params.hpp"  // config_dir()

namespace naostack::runtime {

struct ParticipantOptions {
  std::string profile = "loopback";  // participant profile: loopback | robot
  int domain = -1;                   // -1: NAOSTACK_DOMAIN, else 0
  std::string robot;                 // partition; empty: NAOSTACK_ROBOT, else the host name
  std::string name = "naostack";     // participant name, shown in discovery
  std::filesystem::path config_dir;  // empty: config_dir()
  std::vector<std::string> peers;    // extra unicast discovery peers (robot profile)
  // "ip:port" of a Fast DDS discovery server (`fastdds discovery -i 0`): this participant becomes
  // its client instead of using initial peers. Empty: NAOSTACK_DISCOVERY_SERVER, else none.
  std::string discovery_server;
  // DDS Security (builtin PKI-DH, Access-Permissions, AES-GCM-GMAC) with the material of
  // scripts/make-team-certs.sh in this folder, as identity `security_identity` (files
  // <identity>.pem, <identity>_key.pem, <identity>_permissions.p7s). Empty:
  // NAOSTACK_SECURITY_DIR / NAOSTACK_SECURITY_IDENTITY (identity defaults to the robot name).
  std::filesystem::path security_dir;
  std::string security_identity;
};

// Counts what goes wrong between endpoints, with the last message, for status and tests.
struct EndpointEvents {
  std::atomic<uint64_t> incompatible_qos{0};
  std::atomic<uint64_t> deserialize_errors{0};
  std::atomic<uint64_t> deadline_missed{0};
  std::atomic<uint64_t> liveliness_lost{0};
  std::mutex mu;
  std::vector<std::string> messages;  // newest last, at most 64
  void report(const std::string& msg);
  std::vector<std::string> snapshot();
};

class Participant {
public:
  explicit Participant(const ParticipantOptions& options = {});
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  eprosima::fastdds::dds::DomainParticipant* dds() { return participant_; }
  const std::string& robot() const { return robot_; }
  int domain() const { return domain_; }
  EndpointEvents& events() { return events_; }
  // Whether DDS Security (authentication, access control, encryption) is on for this participant.
  bool secure() const { return secure_; }
  // The participant profile it was made from (loopback: robot-local; robot: network).
  const std::string& profile() const { return profile_; }

  // The topic of that name, creating it (and registering its type, guarded against malformed
  // payloads) on first use. Throws std::runtime_error for an unknown type name.
  eprosima::fastdds::dds::Topic* topic(const std::string& name, const std::string& type_name);

  // A writer with the endpoint profile `profile`, in this robot's partition.
  eprosima::fastdds::dds::DataWriter* create_writer(const std::string& topic_name, const std::string& type_name,
                                                    const std::string& profile,
                                                    eprosima::fastdds::dds::DataWriterListener* listener = nullptr);
  // A reader with profile `profile`; partition "" means this robot's, "*" every robot's.
  eprosima::fastdds::dds::DataReader* create_reader(const std::string& topic_name, const std::string& type_name,
                                                    const std::string& profile,
                                                    eprosima::fastdds::dds::DataReaderListener* listener = nullptr,
                                                    const std::string& partition = "");
  void destroy(eprosima::fastdds::dds::DataWriter* writer);
  void destroy(eprosima::fastdds::dds::DataReader* reader);

private:
  eprosima::fastdds::dds::Publisher* publisher(const std::string& partition);
  eprosima::fastdds::dds::Subscriber* subscriber(const std::string& partition);

  std::mutex mu_;
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  std::string robot_;
  int domain_ = 0;
  bool secure_ = false;
  std::string profile_;
  std::map<std::string, eprosima::fastdds::dds::Topic*> topics_;
  std::map<std::string, eprosima::fastdds::dds::Publisher*> publishers_;
  std::map<std::string, eprosima::fastdds::dds::Subscriber*> subscribers_;
  // Writer profile -> flow controller name (config/qos/flow_controllers.yaml); the names must
  // outlive the participant, Fast DDS keeps the pointers.
  std::map<std::string, std::string> profile_controllers_;
  EndpointEvents events_;
};

// Name of a QoS policy id, for messages ("RELIABILITY").
const char* qos_policy_name(uint32_t id);

// Listeners that count QoS problems into EndpointEvents and say which topic and policy.
class EventWriterListener : public eprosima::fastdds::dds::DataWriterListener {
public:
  EventWriterListener(EndpointEvents& events, std::string topic) : events_(events), topic_(std::move(topic)) {}
  void on_offered_incompatible_qos(eprosima::fastdds::dds::DataWriter*,
                                   const eprosima::fastdds::dds::OfferedIncompatibleQosStatus& status) override;
  void on_offered_deadline_missed(eprosima::fastdds::dds::DataWriter*,
                                  const eprosima::fastdds::dds::OfferedDeadlineMissedStatus& status) override;

private:
  EndpointEvents& events_;
  std::string topic_;
};

class EventReaderListener : public eprosima::fastdds::dds::DataReaderListener {
public:
  EventReaderListener(EndpointEvents& events, std::string topic) : events_(events), topic_(std::move(topic)) {}
  void on_requested_incompatible_qos(eprosima::fastdds::dds::DataReader*,
                                     const eprosima::fastdds::dds::RequestedIncompatibleQosStatus& status) override;
  void on_requested_deadline_missed(eprosima::fastdds::dds::DataReader*,
                                    const eprosima::fastdds::dds::RequestedDeadlineMissedStatus& status) override;
  void on_liveliness_changed(eprosima::fastdds::dds::DataReader*,
                             const eprosima::fastdds::dds::LivelinessChangedStatus& status) override;

protected:
  EndpointEvents& events_;
  std::string topic_;
};

}  // namespace naostack::runtime
