#include "services/runtime/participant.hpp"

#include <unistd.h>

#include <cstdlib>
#include <iostream>
#include <stdexcept>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastrtps/utils/IPLocator.h>

#include "nao_reflect.hpp"
#include "services/runtime/params.hpp"
#include "services/runtime/topics.hpp"
#include "services/runtime/type_layout.hpp"

#include <fastdds/rtps/flowcontrol/FlowControllerDescriptor.hpp>

namespace fdds = eprosima::fastdds::dds;

namespace naostack::runtime {

void EndpointEvents::report(const std::string& msg)
{
  std::cerr << "[naostack] " << msg << std::endl;
  std::lock_guard lock(mu);
  messages.push_back(msg);
  if (messages.size() > 64) {
    messages.erase(messages.begin());
  }
}

std::vector<std::string> EndpointEvents::snapshot()
{
  std::lock_guard lock(mu);
  return messages;
}

namespace {

// Wraps a generated type so that a malformed payload (fastcdr throws on some) is counted and
// dropped instead of taking the process down (DESIGN.md §7).
class GuardedType : public fdds::TopicDataType {
public:
  // plain: whether to offer the type as plain (check_layout: its memory is its CDR encoding).
  GuardedType(fdds::TopicDataType* inner, bool plain, EndpointEvents& events)
      : inner_(inner), plain_(plain), events_(events)
  {
    setName(inner_->getName());
    m_typeSize = inner_->m_typeSize;
    m_isGetKeyDefined = inner_->m_isGetKeyDefined;
  }
  bool serialize(void* data, eprosima::fastrtps::rtps::SerializedPayload_t* payload) override
  {
    return inner_->serialize(data, payload);
  }
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override
  {
    try {
      if (inner_->deserialize(payload, data)) {
        return true;
      }
    } catch (const std::exception&) {
    }
    events_.deserialize_errors++;
    return false;
  }
  std::function<uint32_t()> getSerializedSizeProvider(void* data) override
  {
    return inner_->getSerializedSizeProvider(data);
  }
  bool getKey(void* data, eprosima::fastrtps::rtps::InstanceHandle_t* handle, bool force_md5) override
  {
    return inner_->getKey(data, handle, force_md5);
  }
  void* createData() override { return inner_->createData(); }
  void deleteData(void* data) override { inner_->deleteData(data); }
  bool is_bounded() const override { return inner_->is_bounded(); }
  bool is_plain() const override { return plain_; }
  bool construct_sample(void* memory) const override { return inner_->construct_sample(memory); }

private:
  std::unique_ptr<fdds::TopicDataType> inner_;
  bool plain_;
  EndpointEvents& events_;
};

std::string default_robot()
{
  if (const char* env = std::getenv("NAOSTACK_ROBOT"); env && *env) {
    return env;
  }
  char host[256] = {};
  if (gethostname(host, sizeof host - 1) == 0 && host[0]) {
    return host;
  }
  return "nao";
}

}  // namespace

Participant::Participant(const ParticipantOptions& options)
{
  const auto dir = options.config_dir.empty() ? config_dir() : options.config_dir;
  const auto xml = dir / "qos" / "naostack.xml";
  if (!std::filesystem::exists(xml)) {
    throw std::runtime_error("QoS profiles not found: " + xml.string() + " (set NAOSTACK_CONFIG_DIR)");
  }
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  // Loading the same file twice is harmless; a file that does not parse is not.
  if (factory->load_XML_profiles_file(xml.string()) != ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error(xml.string() + ": Fast DDS could not load the QoS profiles");
  }
  domain_ = options.domain;
  if (domain_ < 0) {
    const char* env = std::getenv("NAOSTACK_DOMAIN");
    domain_ = env && *env ? std::atoi(env) : 0;
  }
  if (domain_ < 0 || domain_ > 232) {
    throw std::runtime_error("DDS domain id must be 0..232, got " + std::to_string(domain_));
  }
  robot_ = options.robot.empty() ? default_robot() : options.robot;
  profile_ = options.profile;

  fdds::DomainParticipantQos qos;
  if (factory->get_participant_qos_from_profile(options.profile, qos) != ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error(xml.string() + ": no participant profile '" + options.profile + "'");
  }
  qos.name(options.name + "@" + robot_);
  std::vector<std::string> peers = options.peers;
  if (const char* env = std::getenv("NAOSTACK_PEERS"); env && *env) {
    std::string s = env;
    size_t pos = 0;
    while (pos <= s.size()) {
      const size_t comma = s.find(',', pos);
      const std::string p = s.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
      if (!p.empty()) peers.push_back(p);
      if (comma == std::string::npos) break;
      pos = comma + 1;
    }
  }
  for (const auto& peer : peers) {
    eprosima::fastrtps::rtps::Locator_t loc;
    eprosima::fastrtps::rtps::IPLocator::setIPv4(loc, peer);
    qos.wire_protocol().builtin.initialPeersList.push_back(loc);
  }
  std::filesystem::path sec_dir = options.security_dir;
  if (const char* env = std::getenv("NAOSTACK_SECURITY_DIR"); sec_dir.empty() && env && *env) sec_dir = env;
  if (!sec_dir.empty()) {
    std::string id = options.security_identity;
    if (const char* env = std::getenv("NAOSTACK_SECURITY_IDENTITY"); id.empty() && env && *env) id = env;
    if (id.empty()) id = robot_;
    const auto file = [&](const std::string& name) {
      const auto f = sec_dir / name;
      if (!std::filesystem::exists(f)) {
        throw std::runtime_error("DDS Security: " + f.string() + " is missing (scripts/make-team-certs.sh makes it)");
      }
      return "file://" + std::filesystem::absolute(f).string();
    };
    auto& props = qos.properties().properties();
    props.emplace_back("dds.sec.auth.plugin", "builtin.PKI-DH");
    props.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_ca", file("ca.pem"));
    props.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_certificate", file(id + ".pem"));
    props.emplace_back("dds.sec.auth.builtin.PKI-DH.private_key", file(id + "_key.pem"));
    props.emplace_back("dds.sec.access.plugin", "builtin.Access-Permissions");
    props.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions_ca", file("ca.pem"));
    props.emplace_back("dds.sec.access.builtin.Access-Permissions.governance", file("governance.p7s"));
    props.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions", file(id + "_permissions.p7s"));
    props.emplace_back("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
    secure_ = true;
  } else if (const char* insecure = std::getenv("NAOSTACK_INSECURE"); insecure && std::string(insecure) == "1") {
    // `naostack deploy --insecure` (a lab without certificates): said at every start of every process.
    std::cerr << "[naostack] WARNING: DDS Security is off (deployed --insecure): anyone on the network can read and "
                 "inject this robot's team topics; not for a game\n";
  }
  std::string server = options.discovery_server;
  if (const char* env = std::getenv("NAOSTACK_DISCOVERY_SERVER"); server.empty() && env && *env) server = env;
  if (!server.empty()) {
    const auto colon = server.rfind(':');
    if (colon == std::string::npos) {
      throw std::runtime_error("discovery server must be ip:port, got '" + server + "'");
    }
    eprosima::fastrtps::rtps::RemoteServerAttributes remote;
    // The GUID prefix `fastdds discovery -i 0` uses.
    remote.ReadguidPrefix("44.53.00.5f.45.50.52.4f.53.49.4d.41");
    eprosima::fastrtps::rtps::Locator_t loc;
    eprosima::fastrtps::rtps::IPLocator::setIPv4(loc, server.substr(0, colon));
    loc.port = static_cast<uint32_t>(std::stoul(server.substr(colon + 1)));
    remote.metatrafficUnicastLocatorList.push_back(loc);
    auto& disc = qos.wire_protocol().builtin.discovery_config;
    disc.discoveryProtocol = eprosima::fastrtps::rtps::DiscoveryProtocol_t::CLIENT;
    disc.m_DiscoveryServers.push_back(remote);
  }
  // Flow controllers (values in config/qos/flow_controllers.yaml, see the comment there).
  const auto fc_file = dir / "qos" / "flow_controllers.yaml";
  if (std::filesystem::exists(fc_file)) {
    const auto fc = Params::load(fc_file);
    for (const auto& key : fc.keys()) {
      if (key.rfind("profiles.", 0) == 0) {
        profile_controllers_[key.substr(9)] = fc.get<std::string>(key);
      }
    }
    for (const auto& [profile, controller] : profile_controllers_) {
      (void)profile;
      bool have = false;
      for (const auto& d : qos.flow_controllers()) have = have || controller == d->name;
      if (have) continue;
      auto d = std::make_shared<eprosima::fastdds::rtps::FlowControllerDescriptor>();
      d->name = controller.c_str();
      d->scheduler = eprosima::fastdds::rtps::FlowControllerSchedulerPolicy::FIFO;
      d->max_bytes_per_period = fc.get<int>("controllers." + controller + ".max_bytes_per_period");
      d->period_ms = static_cast<uint64_t>(fc.get<int>("controllers." + controller + ".period_ms"));
      qos.flow_controllers().push_back(d);
    }
  }
  participant_ = factory->create_participant(static_cast<fdds::DomainId_t>(domain_), qos);
  if (!participant_) {
    throw std::runtime_error("could not create the DDS participant (profile '" + options.profile + "', domain " +
                             std::to_string(domain_) + ")");
  }
}

Participant::~Participant()
{
  if (participant_) {
    participant_->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }
}

fdds::Topic* Participant::topic(const std::string& name, const std::string& type_name)
{
  std::lock_guard lock(mu_);
  if (auto it = topics_.find(name); it != topics_.end()) {
    if (it->second->get_type_name() != type_name) {
      throw std::runtime_error("topic " + name + " is of type " + it->second->get_type_name() + ", not " + type_name);
    }
    return it->second;
  }
  // The checked path for types chosen at run time: a topic of the table has the table's type.
  if (const auto* spec = topics::find(name); spec && type_name != spec->type) {
    throw std::runtime_error("topic " + name + " is " + spec->type + " in the topic table, not " + type_name);
  }
  const auto* info = nao::reflect::find_type(type_name);
  if (!info) {
    throw std::runtime_error("unknown type '" + type_name + "' for topic " + name);
  }
  if (!participant_->find_type(info->name).get()) {
    // Not plain where the C++ layout is not the CDR one (type_layout.hpp): such a type is always
    // serialized, never handed over as bytes.
    fdds::TypeSupport ts(new GuardedType(info->make_type(), offered_as_plain(*info), events_));
    if (ts.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error("could not register type " + type_name);
    }
  }
  auto* t = participant_->create_topic(name, info->name, fdds::TOPIC_QOS_DEFAULT);
  if (!t) {
    throw std::runtime_error("could not create topic " + name);
  }
  topics_[name] = t;
  return t;
}

fdds::Publisher* Participant::publisher(const std::string& partition)
{
  std::lock_guard lock(mu_);
  auto& p = publishers_[partition];
  if (!p) {
    fdds::PublisherQos qos = participant_->get_default_publisher_qos();
    qos.partition().push_back(partition.c_str());
    p = participant_->create_publisher(qos);
    if (!p) throw std::runtime_error("could not create a publisher for partition " + partition);
  }
  return p;
}

fdds::Subscriber* Participant::subscriber(const std::string& partition)
{
  std::lock_guard lock(mu_);
  auto& s = subscribers_[partition];
  if (!s) {
    fdds::SubscriberQos qos = participant_->get_default_subscriber_qos();
    qos.partition().push_back(partition.c_str());
    s = participant_->create_subscriber(qos);
    if (!s) throw std::runtime_error("could not create a subscriber for partition " + partition);
  }
  return s;
}

fdds::DataWriter* Participant::create_writer(const std::string& topic_name, const std::string& type_name,
                                             const std::string& profile, fdds::DataWriterListener* listener)
{
  auto* t = topic(topic_name, type_name);
  auto* pub = publisher(robot_);
  fdds::DataWriterQos qos;
  if (pub->get_datawriter_qos_from_profile(profile, qos) != ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("no data_writer profile '" + profile + "' in naostack.xml (topic " + topic_name + ")");
  }
  if (auto it = profile_controllers_.find(profile); it != profile_controllers_.end()) {
    qos.publish_mode().kind = fdds::ASYNCHRONOUS_PUBLISH_MODE;
    qos.publish_mode().flow_controller_name = it->second.c_str();
  }
  auto* w = pub->create_datawriter(t, qos, listener, fdds::StatusMask::all());
  if (!w) throw std::runtime_error("could not create a writer for " + topic_name + " with profile " + profile);
  return w;
}

fdds::DataReader* Participant::create_reader(const std::string& topic_name, const std::string& type_name,
                                             const std::string& profile, fdds::DataReaderListener* listener,
                                             const std::string& partition)
{
  auto* t = topic(topic_name, type_name);
  auto* sub = subscriber(partition.empty() ? robot_ : partition);
  fdds::DataReaderQos qos;
  if (sub->get_datareader_qos_from_profile(profile, qos) != ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("no data_reader profile '" + profile + "' in naostack.xml (topic " + topic_name + ")");
  }
  auto* r = sub->create_datareader(t, qos, listener, fdds::StatusMask::all());
  if (!r) throw std::runtime_error("could not create a reader for " + topic_name + " with profile " + profile);
  return r;
}

void Participant::destroy(fdds::DataWriter* writer)
{
  if (writer) {
    writer->set_listener(nullptr);
    const_cast<fdds::Publisher*>(writer->get_publisher())->delete_datawriter(writer);
  }
}

void Participant::destroy(fdds::DataReader* reader)
{
  if (reader) {
    reader->set_listener(nullptr);
    const_cast<fdds::Subscriber*>(reader->get_subscriber())->delete_datareader(reader);
  }
}

const char* qos_policy_name(uint32_t id)
{
  switch (id) {
    case fdds::DURABILITY_QOS_POLICY_ID:
      return "DURABILITY";
    case fdds::DEADLINE_QOS_POLICY_ID:
      return "DEADLINE";
    case fdds::LATENCYBUDGET_QOS_POLICY_ID:
      return "LATENCY_BUDGET";
    case fdds::OWNERSHIP_QOS_POLICY_ID:
      return "OWNERSHIP";
    case fdds::LIVELINESS_QOS_POLICY_ID:
      return "LIVELINESS";
    case fdds::RELIABILITY_QOS_POLICY_ID:
      return "RELIABILITY";
    case fdds::DESTINATIONORDER_QOS_POLICY_ID:
      return "DESTINATION_ORDER";
    case fdds::PRESENTATION_QOS_POLICY_ID:
      return "PRESENTATION";
    case fdds::PARTITION_QOS_POLICY_ID:
      return "PARTITION";
    case fdds::DATAREPRESENTATION_QOS_POLICY_ID:
      return "DATA_REPRESENTATION";
    case fdds::DISABLEPOSITIVEACKS_QOS_POLICY_ID:
      return "DISABLE_POSITIVE_ACKS";
    default:
      return "OTHER";
  }
}

void EventWriterListener::on_offered_incompatible_qos(fdds::DataWriter*, const fdds::OfferedIncompatibleQosStatus& s)
{
  // Message first, then the count: whoever sees the count can read the message.
  events_.report("incompatible QoS on " + topic_ + ": a reader requests more than this writer offers (" +
                 qos_policy_name(s.last_policy_id) + ")");
  events_.incompatible_qos++;
}

void EventWriterListener::on_offered_deadline_missed(fdds::DataWriter*, const fdds::OfferedDeadlineMissedStatus&)
{
  events_.deadline_missed++;
}

void EventReaderListener::on_requested_incompatible_qos(fdds::DataReader*,
                                                        const fdds::RequestedIncompatibleQosStatus& s)
{
  events_.report("incompatible QoS on " + topic_ + ": a writer offers less than this reader requests (" +
                 qos_policy_name(s.last_policy_id) + ")");
  events_.incompatible_qos++;
}

void EventReaderListener::on_requested_deadline_missed(fdds::DataReader*, const fdds::RequestedDeadlineMissedStatus&)
{
  events_.deadline_missed++;
}

void EventReaderListener::on_liveliness_changed(fdds::DataReader*, const fdds::LivelinessChangedStatus& s)
{
  if (s.not_alive_count_change > 0) {
    events_.liveliness_lost++;
  }
}

}  // namespace naostack::runtime
