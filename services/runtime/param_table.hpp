// A service's parameters, declared once: key, type, limits or allowed values, unit and one line of
// meaning, bound to a member of the service's own parameter struct. From that one declaration
// come the reader (ParamTable::read), the range checks with the runtime's `file: key 'x': ...`
// errors, and the documentation (describe(): naostack-node --describe and the service READMEs).
// Defaults live only in the YAML file: a struct read through a table has every member set from
// the file, or the read fails naming the file and the key.
//
//   struct Config { int cells; double size_m; };
//   inline const runtime::ParamTable<Config>& config_table()
//   {
//     static const auto t = runtime::ParamTable<Config>()
//         .number("grid.cells", &Config::cells, runtime::in(2, 255), "cells", "cells per side of the grid")
//         .number("grid.size_m", &Config::size_m, runtime::above(0), "m", "side length of the grid");
//     return t;
//   }
//   Config c = config_table().read(params);   // or, in a node: declare(config_table())
//
// DDS-free: the algorithm libraries, their eval tools and unit tests use it as the node does.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <sstream>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "services/runtime/params.hpp"

namespace naostack::runtime {

// What one declared parameter is, as --describe and the READMEs show it.
struct ParamInfo {
  std::string key;
  std::string type;    // "int", "double", "bool", "string", "list of double", ...
  std::string limits;  // "1..100", ">= 0", "> 0", "one of: fake, v4l2", "" (any)
  std::string unit;    // "m", "deg", "Hz", "" (none)
  std::string doc;     // one line of meaning
  std::string value;   // the value as read, in the file's units ("" before a read)
};

// The range a number must lie in (in the file's units).
struct Limits {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;  // lo itself not allowed
  bool hi_open = false;

  bool ok(double v) const
  {
    if (std::isnan(v)) return false;
    if (lo_open ? !(v > lo) : !(v >= lo)) return false;
    if (hi_open ? !(v < hi) : !(v <= hi)) return false;
    return true;
  }
  std::string text() const
  {
    const bool has_lo = std::isfinite(lo);
    const bool has_hi = std::isfinite(hi);
    if (has_lo && has_hi && !lo_open && !hi_open) return show(lo) + ".." + show(hi);
    std::string out;
    if (has_lo) out += (lo_open ? "> " : ">= ") + show(lo);
    if (has_hi) out += (out.empty() ? "" : ", ") + std::string(hi_open ? "< " : "<= ") + show(hi);
    return out;
  }
  static std::string show(double v)
  {
    std::ostringstream s;
    s << v;
    return s.str();
  }
};

// lo <= v <= hi
inline Limits in(double lo, double hi)
{
  return Limits{lo, hi, false, false};
}
// v >= lo
inline Limits at_least(double lo)
{
  return Limits{lo, std::numeric_limits<double>::infinity(), false, false};
}
// v > lo
inline Limits above(double lo)
{
  return Limits{lo, std::numeric_limits<double>::infinity(), true, false};
}
// lo < v < hi
inline Limits between(double lo, double hi)
{
  return Limits{lo, hi, true, true};
}
// any finite number
inline Limits any_number()
{
  return Limits{};
}

template <class S> class ParamTable {
  // The member a reference (member pointer or callable) refers to.
  template <class F> using member_t = std::remove_cv_t<std::remove_reference_t<std::invoke_result_t<F, S&>>>;

public:
  // A number (any integer or floating-point member) within `limits`. `scale` converts the file's
  // unit into the member's (deg -> rad: pi / 180); limits and --describe are in the file's unit.
  // `ref` is a member pointer (&S::x) or a callable returning a reference ([](S& s) -> double& {...}).
  template <class F>
  ParamTable& number(std::string key, F ref, Limits limits, std::string unit, std::string doc, double scale = 1.0)
  {
    using M = member_t<F>;
    static_assert(std::is_arithmetic_v<M> && !std::is_same_v<M, bool>, "number(): an integer or floating member");
    Entry e{std::move(key), std::is_integral_v<M> ? "int" : "double", limits.text(), std::move(unit), std::move(doc)};
    e.read = [ref, limits, scale](const Params& p, const std::string& key, S& s) {
      double v = 0;
      if constexpr (std::is_integral_v<M>) {
        const int64_t i = p.get<int64_t>(key);
        if (static_cast<double>(i) < static_cast<double>(std::numeric_limits<M>::lowest()) ||
            static_cast<double>(i) > static_cast<double>(std::numeric_limits<M>::max())) {
          throw ParamError(p.file_of(key), key, "integer out of range, got " + std::to_string(i));
        }
        v = static_cast<double>(i);
      } else {
        v = p.get<double>(key);
      }
      if (!limits.ok(v)) {
        throw ParamError(p.file_of(key), key, "expected " + limits.text() + ", got " + Limits::show(v));
      }
      if constexpr (std::is_integral_v<M>) {
        std::invoke(ref, s) = static_cast<M>(v);
      } else {
        std::invoke(ref, s) = static_cast<M>(v * scale);
      }
    };
    e.check = [ref, limits, scale](const S& s) -> std::string {
      const double v = static_cast<double>(std::invoke(ref, const_cast<S&>(s))) / scale;
      return limits.ok(v) ? "" : "expected " + limits.text() + ", got " + Limits::show(v);
    };
    e.show = [ref, scale](const S& s) {
      if constexpr (std::is_integral_v<M>) {
        return std::to_string(std::invoke(ref, const_cast<S&>(s)));
      } else {
        return Limits::show(static_cast<double>(std::invoke(ref, const_cast<S&>(s))) / scale);
      }
    };
    entries_.push_back(std::move(e));
    return *this;
  }

  // A boolean.
  template <class F> ParamTable& flag(std::string key, F ref, std::string doc)
  {
    static_assert(std::is_same_v<member_t<F>, bool>, "flag(): a bool member");
    Entry e{std::move(key), "bool", "", "", std::move(doc)};
    e.read = [ref](const Params& p, const std::string& key, S& s) { std::invoke(ref, s) = p.get<bool>(key); };
    e.show = [ref](const S& s) { return std::invoke(ref, const_cast<S&>(s)) ? "true" : "false"; };
    entries_.push_back(std::move(e));
    return *this;
  }

  // A string. `allowed` empty: any text (`non_empty`: but not ""); otherwise one of `allowed`.
  template <class F>
  ParamTable& text(std::string key, F ref, std::vector<std::string> allowed, std::string doc, bool non_empty = false)
  {
    static_assert(std::is_same_v<member_t<F>, std::string>, "text(): a std::string member");
    std::string limits = allowed.empty() ? (non_empty ? "not empty" : "") : "one of: " + join(allowed);
    Entry e{std::move(key), "string", limits, "", std::move(doc)};
    e.read = [ref, allowed, non_empty](const Params& p, const std::string& key, S& s) {
      std::string v = p.get<std::string>(key);
      if (non_empty && v.empty()) throw ParamError(p.file_of(key), key, "must not be empty");
      if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), v) == allowed.end()) {
        throw ParamError(p.file_of(key), key, "expected one of: " + join(allowed) + ", got '" + v + "'");
      }
      std::invoke(ref, s) = std::move(v);
    };
    e.check = [ref, allowed, non_empty](const S& s) -> std::string {
      const std::string& v = std::invoke(ref, const_cast<S&>(s));
      if (non_empty && v.empty()) return "must not be empty";
      if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), v) == allowed.end()) {
        return "expected one of: " + join(allowed) + ", got '" + v + "'";
      }
      return "";
    };
    e.show = [ref](const S& s) { return std::invoke(ref, const_cast<S&>(s)); };
    entries_.push_back(std::move(e));
    return *this;
  }

  // An enumeration written as one of the names in `names` (name, value).
  template <class F, class E = member_t<F>>
  ParamTable& choice(std::string key, F ref, std::vector<std::pair<std::string, E>> names, std::string doc)
  {
    std::vector<std::string> allowed;
    for (const auto& n : names) allowed.push_back(n.first);
    Entry e{std::move(key), "string", "one of: " + join(allowed), "", std::move(doc)};
    e.read = [ref, names, allowed](const Params& p, const std::string& key, S& s) {
      const std::string v = p.get<std::string>(key);
      for (const auto& n : names) {
        if (n.first == v) {
          std::invoke(ref, s) = n.second;
          return;
        }
      }
      throw ParamError(p.file_of(key), key, "expected one of: " + join(allowed) + ", got '" + v + "'");
    };
    e.show = [ref, names](const S& s) {
      for (const auto& n : names) {
        if (n.second == std::invoke(ref, const_cast<S&>(s))) return n.first;
      }
      return std::string("?");
    };
    entries_.push_back(std::move(e));
    return *this;
  }

  // A list of numbers, each within `limits`, with min_n..max_n elements.
  template <class F>
  ParamTable& numbers(std::string key, F ref, Limits limits, size_t min_n, size_t max_n, std::string unit,
                      std::string doc)
  {
    using V = member_t<F>;
    using M = typename V::value_type;
    std::string lim = std::to_string(min_n) + (max_n == min_n ? "" : ".." + std::to_string(max_n)) + " elements";
    if (!limits.text().empty()) lim += ", each " + limits.text();
    Entry e{std::move(key), std::string("list of ") + (std::is_integral_v<M> ? "int" : "double"), lim, std::move(unit),
            std::move(doc)};
    e.read = [ref, limits, min_n, max_n](const Params& p, const std::string& key, S& s) {
      const auto v = p.get<std::vector<double>>(key);
      if (v.size() < min_n || v.size() > max_n) {
        throw ParamError(p.file_of(key), key,
                         "expected " + std::to_string(min_n) + (max_n == min_n ? "" : ".." + std::to_string(max_n)) +
                             " elements, got " + std::to_string(v.size()));
      }
      V out;
      for (size_t i = 0; i < v.size(); ++i) {
        if (!limits.ok(v[i]) || (std::is_integral_v<M> && v[i] != std::floor(v[i]))) {
          throw ParamError(p.file_of(key), key,
                           "element " + std::to_string(i) + ": expected " +
                               (std::is_integral_v<M> ? std::string("an integer ") : std::string()) + limits.text() +
                               ", got " + Limits::show(v[i]));
        }
        out.push_back(static_cast<M>(v[i]));
      }
      std::invoke(ref, s) = std::move(out);
    };
    e.check = [ref, limits, min_n, max_n](const S& s) -> std::string {
      const auto& v = std::invoke(ref, const_cast<S&>(s));
      if (v.size() < min_n || v.size() > max_n) return "has " + std::to_string(v.size()) + " elements";
      for (size_t i = 0; i < v.size(); ++i) {
        if (!limits.ok(static_cast<double>(v[i]))) {
          return "element " + std::to_string(i) + ": expected " + limits.text() + ", got " +
                 Limits::show(static_cast<double>(v[i]));
        }
      }
      return "";
    };
    e.show = [ref](const S& s) {
      std::string out = "[";
      for (const auto& x : std::invoke(ref, const_cast<S&>(s))) {
        out += (out.size() > 1 ? ", " : "") + Limits::show(static_cast<double>(x));
      }
      return out + "]";
    };
    entries_.push_back(std::move(e));
    return *this;
  }

  // A list of strings with min_n..max_n elements.
  template <class F> ParamTable& texts(std::string key, F ref, size_t min_n, size_t max_n, std::string doc)
  {
    static_assert(std::is_same_v<member_t<F>, std::vector<std::string>>, "texts(): a std::vector<std::string>");
    Entry e{std::move(key), "list of string",
            std::to_string(min_n) + (max_n == min_n ? "" : ".." + std::to_string(max_n)) + " elements", "",
            std::move(doc)};
    e.read = [ref, min_n, max_n](const Params& p, const std::string& key, S& s) {
      auto v = p.get<std::vector<std::string>>(key);
      if (v.size() < min_n || v.size() > max_n) {
        throw ParamError(p.file_of(key), key,
                         "expected " + std::to_string(min_n) + ".." + std::to_string(max_n) + " elements, got " +
                             std::to_string(v.size()));
      }
      std::invoke(ref, s) = std::move(v);
    };
    e.show = [ref](const S& s) { return "[" + join(std::invoke(ref, const_cast<S&>(s))) + "]"; };
    entries_.push_back(std::move(e));
    return *this;
  }

  // A rule across parameters, checked after every key is read: `check` returns "" when the values
  // agree, else what is wrong; the error names `key` (the key to change).
  ParamTable& rule(std::string key, std::function<std::string(const S&)> check)
  {
    rules_.push_back({std::move(key), std::move(check)});
    return *this;
  }

  // The parameters of a nested struct, with its keys under `prefix` ("cones.left.").
  template <class F, class N = member_t<F>>
  ParamTable& nested(const std::string& prefix, F ref, const ParamTable<N>& inner)
  {
    for (const auto& ie : inner.entries_) {
      Entry e{prefix + ie.key, ie.type, ie.limits, ie.unit, ie.doc};
      e.read = [ref, ie](const Params& p, const std::string& key, S& s) { ie.read(p, key, std::invoke(ref, s)); };
      if (ie.check) {
        e.check = [ref, ie](const S& s) { return ie.check(std::invoke(ref, const_cast<S&>(s))); };
      }
      e.show = [ref, ie](const S& s) { return ie.show(std::invoke(ref, const_cast<S&>(s))); };
      entries_.push_back(std::move(e));
    }
    for (const auto& r : inner.rules_) {
      rules_.push_back({prefix + r.key, [ref, r](const S& s) { return r.check(std::invoke(ref, const_cast<S&>(s))); }});
    }
    return *this;
  }

  // Reads every declared key (each checked against its limits), then the rules; throws ParamError
  // naming the file the value came from and the key. `prefix`: the keys stand under it in the
  // file ("sonar." -> sonar.min_m, ...).
  S read(const Params& p, const std::string& prefix = "") const
  {
    S s{};
    for (const auto& e : entries_) e.read(p, prefix + e.key, s);
    for (const auto& r : rules_) {
      const std::string what = r.check(s);
      if (!what.empty()) throw ParamError(p.file_of(prefix + r.key), prefix + r.key, what);
    }
    return s;
  }

  // The same limits and rules on a struct built in code (a library checks its config with it):
  // "" when every value is within its limits, else "key: what is wrong" of the first that is not.
  std::string check(const S& s) const
  {
    for (const auto& e : entries_) {
      if (!e.check) continue;
      if (std::string what = e.check(s); !what.empty()) return e.key + ": " + what;
    }
    for (const auto& r : rules_) {
      if (std::string what = r.check(s); !what.empty()) return r.key + ": " + what;
    }
    return "";
  }

  // Every declared parameter; with `values`, each with its value as text.
  std::vector<ParamInfo> describe(const S* values = nullptr) const
  {
    std::vector<ParamInfo> out;
    for (const auto& e : entries_) {
      out.push_back({e.key, e.type, e.limits, e.unit, e.doc, values ? e.show(*values) : std::string()});
    }
    return out;
  }
  size_t size() const { return entries_.size(); }

private:
  template <class> friend class ParamTable;
  struct Entry {
    Entry(std::string k, std::string t, std::string l, std::string u, std::string d)
        : key(std::move(k)), type(std::move(t)), limits(std::move(l)), unit(std::move(u)), doc(std::move(d))
    {}
    std::string key;
    std::string type;
    std::string limits;
    std::string unit;
    std::string doc;
    std::function<void(const Params&, const std::string&, S&)> read;  // (params, key, struct)
    std::function<std::string(const S&)> show;
    std::function<std::string(const S&)> check;  // "" or what is wrong with the member's value
  };
  struct Rule {
    std::string key;
    std::function<std::string(const S&)> check;
  };
  static std::string join(const std::vector<std::string>& v)
  {
    std::string out;
    for (const auto& x : v) out += (out.empty() ? "" : ", ") + x;
    return out;
  }

  std::vector<Entry> entries_;
  std::vector<Rule> rules_;
};

}  // namespace naostack::runtime
