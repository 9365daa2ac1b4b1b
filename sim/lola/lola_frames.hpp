// The simulator's side of the LoLA wire format (DESIGN.md §6): the sensor map it sends every
// frame and the actuator maps it reads back. Internal to naostack_lola_sim (lola_simulator.cpp).
#pragma once

#include <string>

#include <msgpack.hpp>

#include "hal_nao/lola_layout.hpp"
#include "sim/lola/lola_simulator.hpp"

namespace naostack::lola_sim {

// Encodes one sensor map into `frame` (cleared first), in the key order LoLA uses, every float
// as float32. bad_map: a wrongly sized Position array (fault injection).
void encode_sensor_frame(msgpack::sbuffer& frame, const SensorValues& sv, lola::BatteryIndex bi, bool bad_map);

// Applies one actuator map `o` (a msgpack map) to j and a. Returns why the map is bad ("" if it
// is not); j and a are then partly written and to be dropped (LoLA ignores a bad map as a whole).
std::string apply_actuator_map(const msgpack::object& o, JointState& j, ActuatorState& a);

}  // namespace naostack::lola_sim
