#include "tools/chaos/chaos.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "services/runtime/description.hpp"

namespace naostack::chaos {

std::vector<std::string> all_kinds()
{
  return {"kill",           "lola_drop",    "lola_stall", "lola_malformed",
          "lola_truncated", "camera_stall", "disk_full",  "robot_join"};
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
    for (const auto& w : o.warnings) {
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
    if (c.ok) c.detail = std::to_string(o.warnings.size()) + " warnings, each raised by a fault and cleared after it";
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
  out.push_back({"launcher_exit", o.launcher_exit == 0, "exit " + std::to_string(o.launcher_exit)});
  return out;
}

std::string report_json(const Observations& o, const std::vector<Check>& checks, uint32_t seed)
{
  using runtime::append_json_string;
  std::string s;
  auto num = [&s](double v) { s += std::isfinite(v) ? fmt(v) : std::string("null"); };
  auto key = [&s](const char* k) {
    append_json_string(s, k);
    s += ':';
  };
  bool all = true;
  for (const auto& c : checks) all = all && c.ok;
  s += '{';
  key("ok");
  s += all ? "true" : "false";
  s += ",";
  key("seed");
  s += std::to_string(seed) + ",";
  key("duration_s");
  num(o.duration_s);
  s += ",";
  key("checks");
  s += '[';
  for (size_t i = 0; i < checks.size(); ++i) {
    if (i) s += ',';
    s += '{';
    key("name");
    append_json_string(s, checks[i].name);
    s += ',';
    key("ok");
    s += checks[i].ok ? "true" : "false";
    s += ',';
    key("detail");
    append_json_string(s, checks[i].detail);
    s += '}';
  }
  s += "],";
  key("faults");
  s += '[';
  for (size_t i = 0; i < o.faults.size(); ++i) {
    const Fault& f = o.faults[i];
    if (i) s += ',';
    s += '{';
    key("at_s");
    num(f.at_s);
    s += ',';
    key("kind");
    append_json_string(s, f.kind);
    s += ',';
    key("target");
    append_json_string(s, f.target);
    s += ',';
    key("arg");
    num(f.arg);
    s += ',';
    key("end_s");
    num(f.end_s);
    s += ',';
    key("expect_warning");
    append_json_string(s, f.expect_warning);
    s += '}';
  }
  s += "],";
  key("restarts");
  s += '[';
  for (size_t i = 0; i < o.kills.size(); ++i) {
    if (i) s += ',';
    s += '{';
    key("process");
    append_json_string(s, o.kills[i].process);
    s += ',';
    key("killed_at_s");
    num(o.kills[i].at_s);
    s += ',';
    key("ready_again_s");
    num(o.kills[i].ready_again_s);
    s += '}';
  }
  s += "],";
  key("warnings");
  s += '[';
  for (size_t i = 0; i < o.warnings.size(); ++i) {
    if (i) s += ',';
    s += '{';
    key("name");
    append_json_string(s, o.warnings[i].name);
    s += ',';
    key("raised_s");
    num(o.warnings[i].raised_s);
    s += ',';
    key("cleared_s");
    if (o.warnings[i].cleared_s < 0)
      s += "null";
    else
      num(o.warnings[i].cleared_s);
    s += ',';
    key("detail");
    append_json_string(s, o.warnings[i].detail);
    s += '}';
  }
  s += "],";
  key("lola");
  s += '{';
  key("frames");
  s += std::to_string(o.lola_frames) + ",";
  key("missed_replies");
  s += std::to_string(o.missed_total) + ",";
  key("decode_errors");
  s += std::to_string(o.decode_errors) + ",";
  key("reconnects");
  s += std::to_string(o.reconnects) + "},";
  key("logger");
  s += '{';
  key("records_written");
  s += std::to_string(o.records_written) + ",";
  key("records_dropped");
  s += std::to_string(o.records_dropped) + ",";
  key("records_in_files");
  s += std::to_string(o.records_in_files) + ",";
  key("files");
  s += '[';
  for (size_t i = 0; i < o.log_files.size(); ++i) {
    const auto& f = o.log_files[i];
    if (i) s += ',';
    s += '{';
    key("file");
    append_json_string(s, f.file);
    s += ',';
    key("records");
    s += std::to_string(f.records) + ",";
    key("truncated_bytes");
    s += std::to_string(f.truncated_bytes) + ",";
    key("skipped_blocks");
    s += std::to_string(f.skipped_blocks) + ",";
    key("killed_run");
    s += f.killed_run ? "true" : "false";
    s += ',';
    key("error");
    append_json_string(s, f.error);
    s += '}';
  }
  s += "]},";
  key("processes");
  s += '[';
  for (size_t i = 0; i < o.processes.size(); ++i) {
    const auto& p = o.processes[i];
    if (i) s += ',';
    s += '{';
    key("name");
    append_json_string(s, p.name);
    s += ',';
    key("pid");
    s += std::to_string(p.pid) + ",";
    key("started_s");
    num(p.started_s);
    s += ',';
    // Every 10th sample: the series over time without a megabyte of JSON for a long run.
    key("rss_mb");
    s += '[';
    for (size_t k = 0; k < p.rss_mb.size(); k += 10) {
      if (k) s += ',';
      s += '[';
      num(p.rss_mb[k].first);
      s += ',';
      num(p.rss_mb[k].second);
      s += ']';
    }
    s += "],";
    key("open_fds");
    s += '[';
    for (size_t k = 0; k < p.open_fds.size(); k += 10) {
      if (k) s += ',';
      s += '[';
      num(p.open_fds[k].first);
      s += ',' + std::to_string(p.open_fds[k].second) + ']';
    }
    s += "]}";
  }
  s += "],";
  key("monitor_staleness");
  s += '{';
  bool first = true;
  for (const auto& [robot, series] : o.monitor_age_s) {
    if (!first) s += ',';
    first = false;
    std::vector<double> ages;
    for (const auto& [t, a] : series) ages.push_back(a);
    std::sort(ages.begin(), ages.end());
    append_json_string(s, robot);
    s += ":{";
    key("samples");
    s += std::to_string(ages.size()) + ",";
    key("p50_age_s");
    num(ages.empty() ? NAN : ages[ages.size() / 2]);
    s += ',';
    key("max_age_s");
    num(ages.empty() ? NAN : ages.back());
    s += '}';
  }
  s += "},";
  key("drops");
  s += '{';
  first = true;
  for (const auto& [topic, n] : o.drops) {
    if (!first) s += ',';
    first = false;
    append_json_string(s, topic);
    s += ':' + std::to_string(n);
  }
  s += "},";
  key("notes");
  s += '[';
  for (size_t i = 0; i < o.notes.size(); ++i) {
    if (i) s += ',';
    append_json_string(s, o.notes[i]);
  }
  s += "]}";
  return s;
}

}  // namespace naostack::chaos
