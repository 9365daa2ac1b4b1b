// naostack-chaos: the whole sim stack for N minutes with faults arriving on a seeded schedule
// (issue 20). This part has no DDS and no processes: the schedule, what was observed, and the
// verdict, so tests check the rules on their own.
#pragma once
#include <cstdint>
#include <map>
#include <optional>
#include <random>
#include <string>
#include <vector>

namespace naostack::chaos {

// One fault of the schedule. Times are seconds since the stack was first all ready.
struct Fault {
  double at_s = 0;
  std::string kind;    // kill, lola_drop, lola_stall, lola_malformed, lola_truncated, camera_stall,
                       // disk_full, robot_join, link_drop
  std::string target;  // kill: the process; camera_stall: "upper", "lower", "both"
  double arg = 0;      // stalls: ms; malformed/truncated: frames; disk_full, robot_join, link_drop: s
  double end_s = 0;    // when the fault is over (the stall ends, the disk is freed, ...)
  // The warning health must raise while it lasts ("" none required).
  std::string expect_warning;
};

struct ScheduleOptions {
  uint32_t seed = 1;
  double duration_s = 180;
  double first_s = 15;  // steady state first
  double gap_min_s = 5, gap_max_s = 8;
  double quiet_end_s = 30;                // no new fault this close to the end: every one can clear
  std::vector<std::string> kill_targets;  // processes that may be killed
  std::vector<std::string> kinds;         // the kinds to use (all by default)
  std::string join_robot = "chaos2";      // robot_join: the robot that joins and leaves
  int kill_weight = 3;                    // kills per rotation (a killed service is the common fault)
};
std::vector<std::string> all_kinds();
// Deterministic for the same options: the kinds in a seeded shuffled rotation (each kind once,
// kill kill_weight times, before the next rotation), one at a time, with a seeded gap after each
// one's end.
std::vector<Fault> make_schedule(const ScheduleOptions& o);

// How long after a fault's end a warning of this name may still be raised: the health
// thresholds' own windows (restarts over 60 s, lost LoLA frames over 10 s) plus slack.
double clear_allowance_s(const std::string& warning);

// What the runner saw (seconds since all ready).
struct WarningSpan {
  std::string name;
  double raised_s = 0;
  double cleared_s = -1;  // -1: still raised at the end
  std::string detail;     // what health reported with it (the rates of the frame-rate topics)
};
struct KillResult {
  double at_s = 0;
  std::string process;
  double ready_again_s = -1;  // kill to the new process ready; -1 never
};
struct ProcessSeries {
  std::string name;
  uint32_t pid = 0;
  double started_s = 0;                               // first seen
  std::vector<std::pair<double, double>> rss_mb;      // (t, MB)
  std::vector<std::pair<double, uint32_t>> open_fds;  // (t, count)
};
struct Observations {
  std::string robot;  // the robot the run watches (the joining one is Fault::target)
  double duration_s = 0;
  std::vector<Fault> faults;
  std::vector<WarningSpan> warnings;
  std::vector<KillResult> kills;
  std::vector<ProcessSeries> processes;
  // LoLA replies hal_nao missed, with the time each was seen (deltas of HalStatus.missed_replies).
  std::vector<std::pair<double, uint64_t>> missed_replies;
  uint64_t lola_frames = 0, missed_total = 0, decode_errors = 0, reconnects = 0;
  // Logger: records written and dropped (sum over its runs), and the files as read back.
  uint64_t records_written = 0, records_dropped = 0, records_in_files = 0;
  struct LogFile {
    std::string file;
    uint64_t records = 0;
    uint64_t truncated_bytes = 0;
    uint64_t skipped_blocks = 0;
    bool killed_run = false;  // the logger was killed while writing it
    std::string error;
    std::string dropped;  // per topic, from the file's last stats record ("" none)
  };
  std::vector<LogFile> log_files;
  // The monitor's age per robot (its /api/state), sampled once a second.
  std::map<std::string, std::vector<std::pair<double, double>>> monitor_age_s;
  std::map<std::string, std::vector<std::pair<double, bool>>> monitor_online;
  std::map<std::string, uint64_t> drops;  // per topic, as its producer or consumer counts them
  std::vector<std::string> notes;         // e.g. a fault kind that could not run here, and why
  // Warnings the run's layout raises for its whole length, with why (not a fault, not a false
  // alarm: two hosts without DDS Security are `insecure`); the checks leave them out.
  std::map<std::string, std::string> standing_warnings;
  int launcher_exit = 0;
};

struct Check {
  std::string name;
  bool ok = true;
  std::string detail;
};
struct Limits {
  double ready_again_s = 2.0;  // a killed service ready again within this
  double rss_growth_mb = 5.0;  // after the first minute of a process's life
  double rss_after_s = 60.0;
  double fault_grace_s = 2.0;  // LoLA misses this long after a LoLA fault or a kill of hal/sim
  double link_back_s = 10.0;   // the robot online on the monitor again this long after its link is
                               // back (DDS resumes; rediscovery when the lease ran out)
};
std::vector<Check> evaluate(const Observations& o, const Limits& limits = {});

// The report (one JSON object): the schedule, what was seen, the checks.
std::string report_json(const Observations& o, const std::vector<Check>& checks, uint32_t seed);

}  // namespace naostack::chaos
