// A service's parameters as the robot runs them: its real config/<service>.yaml read through its
// declared table. Unit tests and benchmarks start from these; a test that needs another value sets
// that member by name and says why.
#pragma once

#include <string>

#include "services/runtime/param_table.hpp"

namespace naostack::test {

template <class S> S service_params(const runtime::ParamTable<S>& table, const std::string& service)
{
  return table.read(runtime::Params::load(runtime::config_dir() / (service + ".yaml")));
}

}  // namespace naostack::test
