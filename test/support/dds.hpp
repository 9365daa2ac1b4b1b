// Test support for DDS: the options of a test's own participant, on the test's domain (plus an
// offset, so the cases of one test never see each other) and in the robot's partition, on the
// loopback profile every participant here uses.
#pragma once

#include <string>

#include <fastrtps/xmlparser/XMLProfileManager.h>

#include "services/runtime/participant.hpp"
#include "test/support/process.hpp"

namespace naostack::test {

inline runtime::ParticipantOptions participant_options(const std::string& robot, const std::string& name,
                                                       int offset = 0)
{
  runtime::ParticipantOptions po;
  po.domain = domain(offset);
  po.robot = robot;
  po.name = name;
  return po;
}

// Fast DDS's intra-process delivery for the participants created after the call. Off, a reader in
// the test's process gets its samples through the transports, on its own thread, as a reader in
// another process would (on, its callback runs inside the writer's write()).
inline void intra_process_delivery(bool on)
{
  eprosima::fastrtps::LibrarySettingsAttributes lib;
  lib.intraprocess_delivery = on ? eprosima::fastrtps::INTRAPROCESS_FULL : eprosima::fastrtps::INTRAPROCESS_OFF;
  eprosima::fastrtps::xmlparser::XMLProfileManager::library_settings(lib);
}

}  // namespace naostack::test
