#include "services/runtime/diagnostics.hpp"

#include <iostream>

namespace naostack::runtime {

const char* severity_name(Severity s)
{
  switch (s) {
    case Severity::info:
      return "info";
    case Severity::warning:
      return "warning";
    case Severity::error:
      return "error";
  }
  return "?";
}

Diagnostics::Diagnostics(std::string prefix, std::chrono::nanoseconds min_interval, std::ostream* out, Clock clock)
    : prefix_(std::move(prefix)), min_interval_(min_interval), out_(out ? out : &std::cerr), clock_(std::move(clock))
{}

bool Diagnostics::due(std::string_view key, uint64_t& held)
{
  const auto now = clock_ ? clock_() : std::chrono::steady_clock::now();
  std::lock_guard lock(mu_);
  auto it = keys_.find(key);
  if (it == keys_.end()) it = keys_.emplace(std::string(key), KeyState{}).first;
  KeyState& k = it->second;
  if (k.ever && now - k.last < min_interval_) {
    ++k.held;
    ++held_total_;
    return false;
  }
  k.ever = true;
  k.last = now;
  held = k.held;
  k.held = 0;
  ++printed_;
  return true;
}

void Diagnostics::emit(Severity severity, std::string_view message, uint64_t held)
{
  std::string line = "[" + prefix_ + "] " + severity_name(severity) + ": ";
  line += message;
  if (held > 0) line += " (+" + std::to_string(held) + " more held back)";
  line += "\n";
  std::lock_guard lock(mu_);
  *out_ << line << std::flush;
}

void Diagnostics::report(Severity severity, std::string_view key, std::string_view message)
{
  uint64_t held = 0;
  if (due(key, held)) emit(severity, message, held);
}

void Diagnostics::report(Severity severity, std::string_view key, const std::function<std::string()>& make)
{
  uint64_t held = 0;
  if (due(key, held)) emit(severity, make(), held);
}

uint64_t Diagnostics::printed() const
{
  std::lock_guard lock(mu_);
  return printed_;
}

uint64_t Diagnostics::held_back() const
{
  std::lock_guard lock(mu_);
  return held_total_;
}

}  // namespace naostack::runtime
