// naostack-log subcommands as functions (the CLI in main.cpp is a thin argument parser), so tests
// can call them too. Each returns the process exit code and writes its report to `out`.
#pragma once

#include <ostream>
#include <string>
#include <vector>

namespace naostack::logtool {

struct InfoOptions {
  std::string file;
  bool events = true;  // list logged events (logging on/off, errors)
};
int info(const InfoOptions& o, std::ostream& out, std::ostream& err);

struct ExportOptions {
  std::string file;
  std::string out_dir;    // PNG frames <camera>_<n>.png
  std::string video;      // also a video (MJPG in AVI, OpenCV's own encoder); "" = none
  int camera = -1;        // -1 both, 0 upper, 1 lower
  int width = 640;        // output size (the camera frame's aspect: thumbnail pixels 2:1)
  bool overlays = true;   // field boundary, obstacles of the same image
  size_t max_frames = 0;  // 0 = all
  double video_fps = 30;
};
int export_images(const ExportOptions& o, std::ostream& out, std::ostream& err);

struct ReplayOptions {
  std::string file;
  double rate = 1.0;                // 1 = original timing, 2 = twice as fast, 0 = as fast as possible
  std::vector<std::string> topics;  // empty = all
  std::string robot;                // partition; "" = the log's robot
  int domain = -1;
  std::string profile = "loopback";
  double wait_s = 1.0;  // discovery time before the first sample
};
int replay(const ReplayOptions& o, std::ostream& out, std::ostream& err);

struct McapOptions {
  std::string file;
  std::string out;
  bool zstd = true;
  size_t chunk_kb = 1024;
};
int to_mcap(const McapOptions& o, std::ostream& out, std::ostream& err);

}  // namespace naostack::logtool
