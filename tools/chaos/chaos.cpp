#include "tools/chaos/chaos.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "services/runtime/description.hpp"

namespace naostack::chaos {

std::vector<std::string> all_kinds()
{
  return {"kill",         "lola_drop", "lola_stall", "lola_malformed", "lola_truncated",
          "camera_stall", "disk_full", "robot_join", "link_drop"};
}

std::vector<Fault> make_schedule(const ScheduleOptions& o)
{
  std::mt19937 rng(o.seed);
  auto uniform = [&rng](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  auto pick = [&rng](size_t n) { return std::uniform_int_distribution<size_t>(0, n - 1)(rng); };
  std::vector<std::string> kinds = o.kinds.empty() ? all_kinds() : o.kinds;
  if (o.kill_targets.empty()) kinds.erase(std::remove(kinds.begin(), kinds.end(), "kill"), kinds.end());
  std::vector<Fault> out;
  if (kinds.empty()) return out;
  std::vector<std::string> rotation;
  double t = o.first_s;
  for (;;) {
    if (rotation.empty()) {
      rotation = kinds;
      if (std::find(kinds.begin(), kinds.end(), "kill") != kinds.end())
        for (int k = 1; k < o.kill_weight; ++k) rotation.push_back("kill");
      std::shuffle(rotation.begin(), rotation.end(), rng);
    }
    Fault f;
    f.at_s = t;
    f.kind = rotation.back();
    if (f.kind == "kill") {
      f.target = o.kill_targets[pick(o.kill_targets.size())];
      f.end_s = f.at_s + 2.0;  // the limit for being ready again
    } else if (f.kind == "lola_drop") {
      f.end_s = f.at_s + 2.0;  // hal_nao reconnects
    } else if (f.kind == "lola_stall") {
      // Longer than health's sensors_timeout_s (1 s) by more than its 1 s period: no_sensors
      // must be raised at least once.
      f.arg = std::round(uniform(2500, 4000));
      f.end_s = f.at_s + f.arg / 1000.0;
      f.expect_warning = "no_sensors";
    } else if (f.kind == "lola_malformed" || f.kind == "lola_truncated") {
      f.arg = std::round(uniform(5, 40));
      f.end_s = f.at_s + f.arg * 0.012 + 1.0;
    } else if (f.kind == "camera_stall") {
      static const char* cams[] = {"upper", "lower", "both"};
      f.target = cams[pick(3)];
      f.arg = std::round(uniform(3000, 5000));
      f.end_s = f.at_s + f.arg / 1000.0;
      f.expect_warning = "camera";
    } else if (f.kind == "disk_full") {
      f.arg = std::round(uniform(5, 10));
      f.end_s = f.at_s + f.arg;
      f.expect_warning = "logger";
    } else if (f.kind == "robot_join") {
      f.arg = std::round(uniform(20, 30));
      f.end_s = f.at_s + f.arg;
      f.target = o.join_robot;
    } else if (f.kind == "link_drop") {
      // Longer than the monitor's offline_after_s (2.5 s) and its sampling; shorter and longer
      // than nothing in particular: the robot side must not notice either way.
      f.arg = std::round(uniform(6, 15));
      f.end_s = f.at_s + f.arg;
      f.target = "robot-laptop";
    }
    if (f.end_s > o.duration_s - o.quiet_end_s) break;
    rotation.pop_back();
    out.push_back(f);
    t = f.end_s + uniform(o.gap_min_s, o.gap_max_s);
  }
  return out;
}

double clear_allowance_s(const std::string& warning)
{
  // config/health.yaml: restarts counts over restarts_window_s (60 s), lost_frames over
  // lost_frames_window_s (10 s); the rest follow their cause within a period or two.
  if (warning == "restarts") return 65.0;
  if (warning == "lost_frames") return 15.0;
  return 8.0;
}

namespace {

bool lola_fault(const Fault& f)
{
  return f.kind.rfind("lola_", 0) == 0 || (f.kind == "kill" && (f.target == "hal_nao" || f.target == "sim"));
}

std::string fmt(double v)
{
  std::ostringstream s;
  s.precision(3);
  s << std::fixed << v;
  return s.str();
}

}  // namespace

std::vector<Check> evaluate(const Observations& o, const Limits& lim)
{
  std::vector<Check> out;

  {
    Check c{"lola_missed_replies_outside_faults", true, ""};
    uint64_t outside = 0;
    for (const auto& [t, n] : o.missed_replies) {
      bool excused = false;
      for (const auto& f : o.faults)
        excused = excused || (lola_fault(f) && t >= f.at_s - 0.5 && t <= f.end_s + lim.fault_grace_s);
      if (!excused) {
        outside += n;
        c.detail += (c.detail.empty() ? "" : ", ") + std::to_string(n) + " at " + fmt(t) + " s";
      }
    }
    c.ok = outside == 0;
    if (c.ok) c.detail = std::to_string(o.missed_total) + " missed in all, all during LoLA faults or hal/sim kills";
    out.push_back(c);
  }
  {
    Check c{"ready_again_after_kill", true, ""};
    double worst = 0;
    for (const auto& k : o.kills) {
      if (k.ready_again_s < 0 || k.ready_again_s > lim.ready_again_s) {
        c.ok = false;
        c.detail +=
            (c.detail.empty() ? "" : "; ") + k.process + " killed at " + fmt(k.at_s) + " s: " +
            (k.ready_again_s < 0 ? std::string("never ready again") : "ready after " + fmt(k.ready_again_s) + " s");
      }
      worst = std::max(worst, k.ready_again_s);
    }
    if (c.ok) c.detail = std::to_string(o.kills.size()) + " kills, slowest back in " + fmt(worst) + " s";
    out.push_back(c);
  }
  {
    Check c{"rss_growth_after_first_minute", true, ""};
    double worst = 0;
    std::string worst_name;
    for (const auto& p : o.processes) {
      const double from = p.started_s + lim.rss_after_s;
      double base = -1, top = 0;
      for (const auto& [t, mb] : p.rss_mb) {
        if (t < from) continue;
        if (base < 0) base = mb;
        top = std::max(top, mb);
      }
      if (base < 0) continue;  // did not live a minute
      const double growth = top - base;
      if (growth > worst) {
        worst = growth;
        worst_name = p.name + " (pid " + std::to_string(p.pid) + ")";
      }
      if (growth > lim.rss_growth_mb) {
        c.ok = false;
        c.detail += (c.detail.empty() ? "" : "; ") + p.name + " pid " + std::to_string(p.pid) + " grew " + fmt(growth) +
                    " MB after its first minute";
      }
    }
    if (c.ok) c.detail = "largest growth " + fmt(worst) + " MB" + (worst_name.empty() ? "" : " (" + worst_name + ")");
    out.push_back(c);
  }
  {
    Check c{"log_records_lost", true, ""};
    if (o.records_dropped) {
      c.ok = false;
      c.detail = std::to_string(o.records_dropped) + " records dropped by the logger";
      for (const auto& f : o.log_files)
        if (!f.dropped.empty()) c.detail += " (" + f.file + ": " + f.dropped + ")";
    }
    for (const auto& f : o.log_files) {
      std::string bad;
      if (!f.error.empty()) bad = f.error;
      if (f.skipped_blocks) bad = std::to_string(f.skipped_blocks) + " damaged blocks";
      if (f.truncated_bytes && !f.killed_run)
        bad = std::to_string(f.truncated_bytes) + " bytes cut at the end, but the logger was not killed";
      if (!bad.empty()) {
        c.ok = false;
        c.detail += (c.detail.empty() ? "" : "; ") + f.file + ": " + bad;
      }
    }
    if (o.log_files.empty()) {
      c.ok = false;
      c.detail = "no log file was written";
    }
    if (c.ok)
      c.detail = std::to_string(o.records_in_files) + " records in " + std::to_string(o.log_files.size()) +
                 " files, none dropped";
    out.push_back(c);
  }
  {
    Check c{"warnings_clear_after_their_fault", true, ""};
    int standing = 0;
    for (const auto& w : o.warnings) {
      if (o.standing_warnings.count(w.name)) {
        ++standing;
        continue;
      }
      const double until = w.cleared_s < 0 ? o.duration_s : w.cleared_s;
      // The fault that raised it began at most a health period (and transport) before it.
      bool caused = false;
      double deadline = -1;
      for (const auto& f : o.faults) {
        if (f.at_s <= w.raised_s + 0.5 && f.end_s + clear_allowance_s(w.name) >= w.raised_s) caused = true;
        if (f.at_s <= until) deadline = std::max(deadline, f.end_s + clear_allowance_s(w.name));
      }
      if (!caused) {
        c.ok = false;
        c.detail += (c.detail.empty() ? "" : "; ") + w.name + " raised at " + fmt(w.raised_s) + " s with no fault" +
                    (w.detail.empty() ? "" : " (" + w.detail + ")");
      } else if (until > deadline) {
        c.ok = false;
        c.detail +=
            (c.detail.empty() ? "" : "; ") + w.name + " raised at " + fmt(w.raised_s) + " s " +
            (w.cleared_s < 0 ? std::string("still raised at the end") : "cleared only at " + fmt(w.cleared_s) + " s") +
            ", its faults were over by " + fmt(deadline - clear_allowance_s(w.name)) + " s";
      }
    }
    if (c.ok)
      c.detail = std::to_string(o.warnings.size() - static_cast<size_t>(standing)) +
                 " warnings, each raised by a fault and cleared after it" +
                 (standing ? " (" + std::to_string(standing) + " of the layout left out)" : "");
    out.push_back(c);
  }
  {
    Check c{"warning_while_fault_lasts", true, ""};
    int n = 0;
    for (const auto& f : o.faults) {
      if (f.expect_warning.empty()) continue;
      ++n;
      bool seen = false;
      for (const auto& w : o.warnings) {
        const double until = w.cleared_s < 0 ? o.duration_s : w.cleared_s;
        seen = seen || (w.name == f.expect_warning && w.raised_s <= f.end_s + 1.5 && until >= f.at_s);
      }
      if (!seen) {
        c.ok = false;
        c.detail +=
            (c.detail.empty() ? "" : "; ") + f.kind + " at " + fmt(f.at_s) + " s raised no '" + f.expect_warning + "'";
      }
    }
    if (c.ok) c.detail = std::to_string(n) + " faults that must warn, each did";
    out.push_back(c);
  }
  {
    Check c{"robot_join_and_leave_on_the_monitor", true, ""};
    int n = 0;
    for (const auto& f : o.faults) {
      if (f.kind != "robot_join") continue;
      ++n;
      const auto it = o.monitor_online.find(f.target);
      bool on = false, off_after = false, seen_after = false;
      if (it != o.monitor_online.end()) {
        for (const auto& [t, online] : it->second) {
          if (t >= f.at_s && t <= f.end_s && online) on = true;
          if (t > f.end_s + 8.0) {
            seen_after = true;
            off_after = off_after || !online;
          }
        }
      }
      if (!on) {
        c.ok = false;
        c.detail += (c.detail.empty() ? "" : "; ") + f.target + " never online on the monitor while it ran";
      } else if (seen_after && !off_after) {
        c.ok = false;
        c.detail += (c.detail.empty() ? "" : "; ") + f.target + " still online on the monitor after it left";
      }
    }
    if (c.ok) c.detail = std::to_string(n) + " robots joined and left, the monitor showed both";
    out.push_back(c);
  }
  {
    Check c{"link_drop_on_the_monitor", true, ""};
    int n = 0;
    double slowest = 0;
    for (const auto& f : o.faults) {
      if (f.kind != "link_drop") continue;
      ++n;
      const auto it = o.monitor_online.find(o.robot);
      bool off = false;
      double back = -1;
      if (it != o.monitor_online.end()) {
        for (const auto& [t, online] : it->second) {
          if (t >= f.at_s && t <= f.end_s && !online) off = true;
          if (t >= f.end_s && online && back < 0) back = t - f.end_s;
        }
      }
      if (!off) {
        c.ok = false;
        c.detail += (c.detail.empty() ? "" : "; ") + std::string("link down at ") + fmt(f.at_s) + " s for " +
                    fmt(f.arg) + " s: the monitor never showed " + o.robot + " offline";
      } else if (back < 0 || back > lim.link_back_s) {
        c.ok = false;
        c.detail += (c.detail.empty() ? "" : "; ") + std::string("link up again at ") + fmt(f.end_s) +
                    " s: " + o.robot + " " +
                    (back < 0 ? std::string("never online again") : "online only after " + fmt(back) + " s");
      }
      slowest = std::max(slowest, back);
    }
    if (c.ok)
      c.detail = std::to_string(n) + " link drops, each shown offline, online again at most " + fmt(slowest) +
                 " s after the link was back";
    out.push_back(c);
  }
  out.push_back({"launcher_exit", o.launcher_exit == 0, "exit " + std::to_string(o.launcher_exit)});
  return out;
}

namespace {

// A JSON text written in order: values and keys get their commas themselves.
class JsonOut {
public:
  JsonOut& open(char c)
  {
    sep();
    s_ += c;
    first_ = true;
    return *this;
  }
  JsonOut& close(char c)
  {
    s_ += c;
    first_ = false;
    return *this;
  }
  JsonOut& key(const std::string& k)
  {
    sep();
    runtime::append_json_string(s_, k);
    s_ += ':';
    first_ = true;
    return *this;
  }
  JsonOut& value(const std::string& v)
  {
    sep();
    runtime::append_json_string(s_, v);
    return *this;
  }
  JsonOut& value(const char* v) { return value(std::string(v)); }
  JsonOut& value(double v)
  {
    sep();
    s_ += std::isfinite(v) ? fmt(v) : std::string("null");
    return *this;
  }
  JsonOut& value(uint64_t v)
  {
    sep();
    s_ += std::to_string(v);
    return *this;
  }
  JsonOut& value(bool v)
  {
    sep();
    s_ += v ? "true" : "false";
    return *this;
  }
  template <class T> JsonOut& field(const std::string& k, const T& v) { return key(k).value(v); }
  // A time series as [[t, v], ...], every `step`th point.
  template <class V> JsonOut& series(const std::string& k, const std::vector<std::pair<double, V>>& xs, size_t step)
  {
    key(k).open('[');
    for (size_t i = 0; i < xs.size(); i += step)
      open('[').value(xs[i].first).value(static_cast<double>(xs[i].second)).close(']');
    return close(']');
  }
  const std::string& str() const { return s_; }

private:
  void sep()
  {
    if (!first_) s_ += ',';
    first_ = false;
  }
  std::string s_;
  bool first_ = true;
};

}  // namespace

std::string report_json(const Observations& o, const std::vector<Check>& checks, uint32_t seed)
{
  bool all = true;
  for (const auto& c : checks) all = all && c.ok;
  JsonOut j;
  j.open('{').field("ok", all).field("seed", uint64_t{seed}).field("duration_s", o.duration_s);
  j.key("checks").open('[');
  for (const auto& c : checks) j.open('{').field("name", c.name).field("ok", c.ok).field("detail", c.detail).close('}');
  j.close(']');
  j.key("faults").open('[');
  for (const Fault& f : o.faults) {
    j.open('{').field("at_s", f.at_s).field("kind", f.kind).field("target", f.target).field("arg", f.arg);
    j.field("end_s", f.end_s).field("expect_warning", f.expect_warning).close('}');
  }
  j.close(']');
  j.key("restarts").open('[');
  for (const auto& k : o.kills)
    j.open('{')
        .field("process", k.process)
        .field("killed_at_s", k.at_s)
        .field("ready_again_s", k.ready_again_s)
        .close('}');
  j.close(']');
  j.key("warnings").open('[');
  for (const auto& w : o.warnings) {
    j.open('{').field("name", w.name).field("raised_s", w.raised_s);
    j.field("cleared_s", w.cleared_s < 0 ? NAN : w.cleared_s).field("detail", w.detail).close('}');
  }
  j.close(']');
  j.key("lola").open('{').field("frames", o.lola_frames).field("missed_replies", o.missed_total);
  j.field("decode_errors", o.decode_errors).field("reconnects", o.reconnects).close('}');
  j.key("logger").open('{').field("records_written", o.records_written).field("records_dropped", o.records_dropped);
  j.field("records_in_files", o.records_in_files).key("files").open('[');
  for (const auto& f : o.log_files) {
    j.open('{').field("file", f.file).field("records", f.records).field("truncated_bytes", f.truncated_bytes);
    j.field("skipped_blocks", f.skipped_blocks).field("killed_run", f.killed_run).field("error", f.error);
    j.field("dropped", f.dropped).close('}');
  }
  j.close(']').close('}');
  // Every 10th sample: the series over time without a megabyte of JSON for a long run.
  j.key("processes").open('[');
  for (const auto& p : o.processes) {
    j.open('{').field("name", p.name).field("pid", uint64_t{p.pid}).field("started_s", p.started_s);
    j.series("rss_mb", p.rss_mb, 10).series("open_fds", p.open_fds, 10).close('}');
  }
  j.close(']');
  j.key("monitor_staleness").open('{');
  for (const auto& [robot, series] : o.monitor_age_s) {
    std::vector<double> ages;
    for (const auto& [t, a] : series) ages.push_back(a);
    std::sort(ages.begin(), ages.end());
    j.key(robot).open('{').field("samples", uint64_t{ages.size()});
    j.field("p50_age_s", ages.empty() ? NAN : ages[ages.size() / 2])
        .field("max_age_s", ages.empty() ? NAN : ages.back());
    j.close('}');
  }
  j.close('}');
  j.key("drops").open('{');
  for (const auto& [topic, n] : o.drops) j.field(topic, n);
  j.close('}');
  j.key("standing_warnings").open('{');
  for (const auto& [name, why] : o.standing_warnings) j.field(name, why);
  j.close('}');
  j.key("notes").open('[');
  for (const auto& n : o.notes) j.value(n);
  j.close(']').close('}');
  return j.str();
}

}  // namespace naostack::chaos
