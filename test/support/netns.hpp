// Test support: the network-namespace LAN of tools/chaos/lan.hpp under the tests' names.
#pragma once

#include "tools/chaos/lan.hpp"

namespace naostack::test {
using netns::ip_tool;
using netns::Lan;
using netns::sh;
}  // namespace naostack::test
