#include "test/interop/cyclone/cyclone_qos.hpp"

#include <tinyxml2.h>

#include <stdexcept>

namespace naostack::interop {

namespace {

const tinyxml2::XMLElement* child(const tinyxml2::XMLElement* e, const char* name)
{
  return e ? e->FirstChildElement(name) : nullptr;
}

std::string text(const tinyxml2::XMLElement* e)
{
  return e && e->GetText() ? e->GetText() : "";
}

// <period><sec>1</sec><nanosec>5</nanosec></period> -> ns; absent -> DDS_INFINITY
dds_duration_t duration(const tinyxml2::XMLElement* e)
{
  if (!e) return DDS_INFINITY;
  const std::string sec = text(child(e, "sec"));
  const std::string nsec = text(child(e, "nanosec"));
  return DDS_SECS(sec.empty() ? 0 : std::stoll(sec)) + (nsec.empty() ? 0 : std::stoll(nsec));
}

}  // namespace

dds_qos_t* qos_from_profile(const std::string& xml_file, const std::string& profile, bool writer,
                            const std::string& partition)
{
  tinyxml2::XMLDocument doc;
  if (doc.LoadFile(xml_file.c_str()) != tinyxml2::XML_SUCCESS) {
    throw std::runtime_error(xml_file + ": cannot parse");
  }
  const auto* profiles = child(doc.FirstChildElement("dds"), "profiles");
  const char* tag = writer ? "data_writer" : "data_reader";
  const tinyxml2::XMLElement* p = nullptr;
  for (auto* e = child(profiles, tag); e; e = e->NextSiblingElement(tag)) {
    if (profile == (e->Attribute("profile_name") ? e->Attribute("profile_name") : "")) p = e;
  }
  if (!p) throw std::runtime_error(xml_file + ": no " + tag + " profile '" + profile + "'");
  const auto* q = child(p, "qos");
  dds_qos_t* qos = dds_create_qos();
  const std::string rel = text(child(child(q, "reliability"), "kind"));
  if (rel == "RELIABLE") {
    dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  } else {
    dds_qset_reliability(qos, DDS_RELIABILITY_BEST_EFFORT, 0);
  }
  const std::string dur = text(child(child(q, "durability"), "kind"));
  dds_qset_durability(qos, dur == "TRANSIENT_LOCAL" ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
  const auto* hist = child(child(p, "topic"), "historyQos");
  const std::string depth = text(child(hist, "depth"));
  if (text(child(hist, "kind")) == "KEEP_ALL") {
    dds_qset_history(qos, DDS_HISTORY_KEEP_ALL, 0);
  } else {
    dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, depth.empty() ? 1 : std::stoi(depth));
  }
  if (const auto* d = child(child(q, "deadline"), "period")) dds_qset_deadline(qos, duration(d));
  if (const auto* l = child(q, "liveliness")) {
    dds_qset_liveliness(qos, DDS_LIVELINESS_AUTOMATIC, duration(child(l, "lease_duration")));
  }
  if (const auto* l = child(child(q, "lifespan"), "duration")) dds_qset_lifespan(qos, duration(l));
  dds_qset_partition1(qos, partition.c_str());
  return qos;
}

}  // namespace naostack::interop
