// Service parameters from YAML config files, validated at start-up.
//
// A node reads every parameter it has with get<T>(key); keys are dotted paths into nested maps
// ("cones.left.angle_deg"). Base file first, then overlays (per robot, per scenario) that may only
// change keys the base file has. After the node is constructed the host calls check_all_used():
// a key in a file that no code reads is an error too, so a typo never goes unnoticed.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace naostack::runtime {

// The config folder: NAOSTACK_CONFIG_DIR, else ../share/naostack/config next to the binary
// (installed), else the source tree's config/ the build was made from.
std::filesystem::path config_dir();
// The folder of the running executable (/proc/self/exe); empty if it cannot be read.
std::filesystem::path executable_dir();

// Names the file and the key: "config/us_obstacles.yaml: key 'grid.cells': expected an integer".
class ParamError : public std::runtime_error {
public:
  ParamError(const std::string& file, const std::string& key, const std::string& what);
  const std::string& file() const { return file_; }
  const std::string& key() const { return key_; }

private:
  std::string file_;
  std::string key_;
};

class Params {
public:
  Params() = default;

  // Loads base then overlays; throws ParamError on unreadable files, YAML syntax errors and
  // overlay keys the base does not have.
  static Params load(const std::filesystem::path& base, const std::vector<std::filesystem::path>& overlays = {});
  // Parameters from YAML text (tests, tools); `origin` names it in errors.
  static Params from_string(const std::string& yaml, const std::string& origin);

  bool has(const std::string& key) const { return values_.count(key) != 0; }
  // T: bool, int, int64_t, uint32_t, double, float, std::string, std::vector<double>,
  // std::vector<std::string>. Throws ParamError when missing or of the wrong type.
  template <class T> T get(const std::string& key) const;
  // Throws ParamError naming every key that was in a file but never read.
  void check_all_used() const;
  // Stable hash of every key and value (health reports it, logs carry it).
  std::string hash() const;
  // Where the parameters came from (the base file), for messages.
  const std::string& origin() const { return origin_; }
  // The file a key's value came from (an overlay's, where one set it); origin() if not set.
  const std::string& file_of(const std::string& key) const;
  std::vector<std::string> keys() const;

private:
  struct Value {
    std::string file;
    bool is_list = false;
    std::string scalar;
    std::vector<std::string> list;
  };
  const Value& find(const std::string& key) const;
  void merge_file(const std::filesystem::path& file, bool overlay);
  void merge_text(const std::string& text, const std::string& origin, bool overlay);

  std::string origin_;
  std::map<std::string, Value> values_;
  mutable std::set<std::string> used_;
};

}  // namespace naostack::runtime
