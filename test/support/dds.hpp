// Test support for DDS: the options of a test's own participant, on the test's domain (plus an
// offset, so the cases of one test never see each other) and in the robot's partition, on the
// loopback profile every participant here uses.
#pragma once

#include <string>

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

}  // namespace naostack::test
