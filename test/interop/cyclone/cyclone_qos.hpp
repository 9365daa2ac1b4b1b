// Cyclone DDS QoS built from the same profiles the Fast DDS side uses (config/qos/naostack.xml),
// so the interop tests check the real profiles against each other, not a second copy of them.
#pragma once

#include <dds/dds.h>

#include <string>

namespace naostack::interop {

// A new dds_qos_t for the data_writer (writer = true) or data_reader profile `profile`, with the
// robot's partition. Throws std::runtime_error when the file or profile is missing.
dds_qos_t* qos_from_profile(const std::string& xml_file, const std::string& profile, bool writer,
                            const std::string& partition);

}  // namespace naostack::interop
