#include "services/runtime/params.hpp"

#include <yaml-cpp/yaml.h>

#include <charconv>
#include <cstdlib>
#include <cmath>
#include <fstream>
#include <sstream>

#ifndef NAOSTACK_SOURCE_CONFIG_DIR
#define NAOSTACK_SOURCE_CONFIG_DIR ""
#endif

namespace naostack::runtime {

std::filesystem::path executable_dir()
{
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::filesystem::path() : exe.parent_path();
}

std::filesystem::path config_dir()
{
  if (const char* env = std::getenv("NAOSTACK_CONFIG_DIR"); env && *env) {
    return env;
  }
  if (const auto bin = executable_dir(); !bin.empty()) {
    const auto installed = bin.parent_path() / "share" / "naostack" / "config";
    if (std::filesystem::exists(installed / "qos" / "naostack.xml")) {
      return installed;
    }
  }
  return NAOSTACK_SOURCE_CONFIG_DIR;
}

ParamError::ParamError(const std::string& file, const std::string& key, const std::string& what)
    : std::runtime_error(file + ": " + (key.empty() ? std::string() : "key '" + key + "': ") + what), file_(file),
      key_(key)
{}

namespace {

void flatten(const YAML::Node& node, const std::string& prefix, const std::string& file,
             std::map<std::string, std::vector<std::string>>& scalars, std::map<std::string, bool>& is_list)
{
  if (node.IsMap()) {
    for (const auto& kv : node) {
      const std::string k = kv.first.as<std::string>();
      flatten(kv.second, prefix.empty() ? k : prefix + "." + k, file, scalars, is_list);
    }
  } else if (node.IsSequence()) {
    std::vector<std::string> items;
    for (const auto& e : node) {
      if (!e.IsScalar()) {
        throw ParamError(file, prefix, "lists may hold only plain values");
      }
      items.push_back(e.as<std::string>());
    }
    scalars[prefix] = items;
    is_list[prefix] = true;
  } else if (node.IsScalar()) {
    scalars[prefix] = {node.as<std::string>()};
    is_list[prefix] = false;
  } else if (node.IsNull()) {
    throw ParamError(file, prefix, "has no value");
  }
}

template <class I> bool parse_int(const std::string& s, I& out)
{
  const char* b = s.data();
  const char* e = s.data() + s.size();
  auto r = std::from_chars(b, e, out);
  return r.ec == std::errc() && r.ptr == e;
}

bool parse_double(const std::string& s, double& out)
{
  // from_chars for double is in libstdc++ 11+.
  const char* b = s.data();
  const char* e = s.data() + s.size();
  auto r = std::from_chars(b, e, out);
  return r.ec == std::errc() && r.ptr == e && std::isfinite(out);
}

}  // namespace

Params Params::load(const std::filesystem::path& base, const std::vector<std::filesystem::path>& overlays)
{
  Params p;
  p.origin_ = base.string();
  p.merge_file(base, false);
  for (const auto& o : overlays) {
    p.merge_file(o, true);
  }
  return p;
}

Params Params::from_string(const std::string& yaml, const std::string& origin)
{
  Params p;
  p.origin_ = origin;
  p.merge_text(yaml, origin, false);
  return p;
}

void Params::merge_file(const std::filesystem::path& file, bool overlay)
{
  std::ifstream in(file);
  if (!in) {
    throw ParamError(file.string(), "", "cannot open the config file");
  }
  std::stringstream ss;
  ss << in.rdbuf();
  merge_text(ss.str(), file.string(), overlay);
}

void Params::merge_text(const std::string& text, const std::string& origin, bool overlay)
{
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ParamError(origin, "", "YAML error at line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  if (root.IsNull()) {
    return;
  }
  if (!root.IsMap()) {
    throw ParamError(origin, "", "the top level must be a map of keys");
  }
  std::map<std::string, std::vector<std::string>> scalars;
  std::map<std::string, bool> is_list;
  flatten(root, "", origin, scalars, is_list);
  for (auto& [key, vals] : scalars) {
    if (overlay && !values_.count(key)) {
      throw ParamError(origin, key, "overlay sets a key the base config (" + origin_ + ") does not have");
    }
    Value v;
    v.file = origin;
    v.is_list = is_list[key];
    if (v.is_list) {
      v.list = vals;
    } else {
      v.scalar = vals.front();
    }
    values_[key] = v;
  }
}

const Params::Value& Params::find(const std::string& key) const
{
  auto it = values_.find(key);
  if (it == values_.end()) {
    throw ParamError(origin_, key, "missing (every parameter must be set in the config file)");
  }
  used_.insert(key);
  return it->second;
}

template <> std::string Params::get<std::string>(const std::string& key) const
{
  const Value& v = find(key);
  if (v.is_list) {
    throw ParamError(v.file, key, "expected a single value, got a list");
  }
  return v.scalar;
}

template <> bool Params::get<bool>(const std::string& key) const
{
  const std::string s = get<std::string>(key);
  if (s == "true" || s == "True" || s == "yes" || s == "on") return true;
  if (s == "false" || s == "False" || s == "no" || s == "off") return false;
  throw ParamError(find(key).file, key, "expected true or false, got '" + s + "'");
}

template <> int64_t Params::get<int64_t>(const std::string& key) const
{
  const std::string s = get<std::string>(key);
  int64_t out = 0;
  if (!parse_int(s, out)) {
    throw ParamError(find(key).file, key, "expected an integer, got '" + s + "'");
  }
  return out;
}

template <> int Params::get<int>(const std::string& key) const
{
  const int64_t v = get<int64_t>(key);
  if (v < INT32_MIN || v > INT32_MAX) {
    throw ParamError(find(key).file, key, "integer out of range");
  }
  return static_cast<int>(v);
}

template <> uint32_t Params::get<uint32_t>(const std::string& key) const
{
  const int64_t v = get<int64_t>(key);
  if (v < 0 || v > static_cast<int64_t>(UINT32_MAX)) {
    throw ParamError(find(key).file, key, "expected a non-negative integer, got " + std::to_string(v));
  }
  return static_cast<uint32_t>(v);
}

template <> double Params::get<double>(const std::string& key) const
{
  const std::string s = get<std::string>(key);
  double out = 0;
  if (!parse_double(s, out)) {
    throw ParamError(find(key).file, key, "expected a number, got '" + s + "'");
  }
  return out;
}

template <> float Params::get<float>(const std::string& key) const
{
  return static_cast<float>(get<double>(key));
}

template <> std::vector<std::string> Params::get<std::vector<std::string>>(const std::string& key) const
{
  const Value& v = find(key);
  if (!v.is_list) {
    throw ParamError(v.file, key, "expected a list, got '" + v.scalar + "'");
  }
  return v.list;
}

template <> std::vector<double> Params::get<std::vector<double>>(const std::string& key) const
{
  const Value& v = find(key);
  if (!v.is_list) {
    throw ParamError(v.file, key, "expected a list of numbers, got '" + v.scalar + "'");
  }
  std::vector<double> out;
  for (size_t i = 0; i < v.list.size(); ++i) {
    double d = 0;
    if (!parse_double(v.list[i], d)) {
      throw ParamError(v.file, key, "element " + std::to_string(i) + ": expected a number, got '" + v.list[i] + "'");
    }
    out.push_back(d);
  }
  return out;
}

const std::string& Params::file_of(const std::string& key) const
{
  auto it = values_.find(key);
  return it == values_.end() ? origin_ : it->second.file;
}

void Params::check_all_used() const
{
  std::string unknown;
  std::string file;
  for (const auto& [key, v] : values_) {
    if (!used_.count(key)) {
      unknown += (unknown.empty() ? "" : ", ") + key;
      if (file.empty()) file = v.file;
    }
  }
  if (!unknown.empty()) {
    throw ParamError(file, unknown, "unknown key (no parameter of this name; misspelt?)");
  }
}

std::vector<std::string> Params::keys() const
{
  std::vector<std::string> out;
  for (const auto& kv : values_) out.push_back(kv.first);
  return out;
}

std::string Params::hash() const
{
  // FNV-1a over "key=value;" in key order: stable across runs and machines.
  uint64_t h = 1469598103934665603ull;
  auto add = [&](const std::string& s) {
    for (unsigned char c : s) {
      h ^= c;
      h *= 1099511628211ull;
    }
  };
  for (const auto& [key, v] : values_) {
    add(key);
    add("=");
    if (v.is_list) {
      for (const auto& e : v.list) {
        add(e);
        add(",");
      }
    } else {
      add(v.scalar);
    }
    add(";");
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

}  // namespace naostack::runtime
