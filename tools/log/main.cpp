// naostack-log: look into, export, replay and convert naostack log files (docs/log_format.md).
#include <cstdlib>
#include <iostream>
#include <string>

#include "tools/log/log_tool.hpp"

namespace {

void usage(std::ostream& o)
{
  o << "usage: naostack-log COMMAND FILE [options]\n\n"
       "  info FILE                      topics, counts, rates, duration, drops, damage\n"
       "  export FILE [--out DIR] [--video OUT.avi] [--camera upper|lower] [--width PX]\n"
       "              [--no-overlays] [--max-frames N] [--fps F]\n"
       "                                 thumbnails as PNG frames (and/or an MJPG video) with the\n"
       "                                 field boundary and obstacles perceived in that image\n"
       "  replay FILE [--rate X] [--fast] [--topics a,b] [--robot NAME] [--domain N]\n"
       "              [--profile loopback|robot] [--wait S]\n"
       "                                 publishes the log on DDS at its original timing (X times\n"
       "                                 faster with --rate, as fast as possible with --fast)\n"
       "  mcap FILE OUT.mcap [--compression zstd|none] [--chunk-kb N]\n"
       "                                 MCAP (CDR messages, omgidl schemas) for Foxglove\n";
}

std::vector<std::string> split(const std::string& s)
{
  std::vector<std::string> v;
  size_t pos = 0;
  while (pos <= s.size()) {
    const size_t c = s.find(',', pos);
    const std::string p = s.substr(pos, c == std::string::npos ? std::string::npos : c - pos);
    if (!p.empty()) v.push_back(p);
    if (c == std::string::npos) break;
    pos = c + 1;
  }
  return v;
}

}  // namespace

int main(int argc, char** argv)
{
  using namespace naostack::logtool;
  if (argc < 2 || std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h") {
    usage(argc < 2 ? std::cerr : std::cout);
    return argc < 2 ? 2 : 0;
  }
  const std::string cmd = argv[1];
  std::vector<std::string> pos;
  std::vector<std::pair<std::string, std::string>> opts;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    if (a.rfind("--", 0) == 0) {
      const bool flag = a == "--fast" || a == "--no-overlays";
      if (!flag && i + 1 >= argc) {
        std::cerr << "naostack-log: " << a << " needs a value\n";
        return 2;
      }
      opts.emplace_back(a, flag ? "" : argv[++i]);
    } else {
      pos.push_back(a);
    }
  }
  auto bad = [&](const std::string& what) {
    std::cerr << "naostack-log " << cmd << ": " << what << "\n";
    usage(std::cerr);
    return 2;
  };
  if (pos.empty()) return bad("missing FILE");
  try {
    if (cmd == "info") {
      InfoOptions o;
      o.file = pos[0];
      if (!opts.empty()) return bad("unknown option " + opts.front().first);
      return info(o, std::cout, std::cerr);
    }
    if (cmd == "export") {
      ExportOptions o;
      o.file = pos[0];
      for (const auto& [k, v] : opts) {
        if (k == "--out")
          o.out_dir = v;
        else if (k == "--video")
          o.video = v;
        else if (k == "--camera") {
          if (v != "upper" && v != "lower") return bad("--camera is upper or lower");
          o.camera = v == "upper" ? 0 : 1;
        } else if (k == "--width")
          o.width = std::stoi(v);
        else if (k == "--no-overlays")
          o.overlays = false;
        else if (k == "--max-frames")
          o.max_frames = std::stoul(v);
        else if (k == "--fps")
          o.video_fps = std::stod(v);
        else
          return bad("unknown option " + k);
      }
      if (o.width < 40 || o.width > 4096) return bad("--width must be 40..4096");
      return export_images(o, std::cout, std::cerr);
    }
    if (cmd == "replay") {
      ReplayOptions o;
      o.file = pos[0];
      for (const auto& [k, v] : opts) {
        if (k == "--rate")
          o.rate = std::stod(v);
        else if (k == "--fast")
          o.rate = 0;
        else if (k == "--topics")
          o.topics = split(v);
        else if (k == "--robot")
          o.robot = v;
        else if (k == "--domain")
          o.domain = std::stoi(v);
        else if (k == "--profile")
          o.profile = v;
        else if (k == "--wait")
          o.wait_s = std::stod(v);
        else
          return bad("unknown option " + k);
      }
      if (o.rate < 0) return bad("--rate must be positive");
      return replay(o, std::cout, std::cerr);
    }
    if (cmd == "mcap") {
      McapOptions o;
      o.file = pos[0];
      if (pos.size() < 2) return bad("missing OUT.mcap");
      o.out = pos[1];
      for (const auto& [k, v] : opts) {
        if (k == "--compression") {
          if (v != "zstd" && v != "none") return bad("--compression is zstd or none");
          o.zstd = v == "zstd";
        } else if (k == "--chunk-kb")
          o.chunk_kb = std::stoul(v);
        else
          return bad("unknown option " + k);
      }
      return to_mcap(o, std::cout, std::cerr);
    }
  } catch (const std::invalid_argument&) {
    return bad("a numeric option is not a number");
  } catch (const std::out_of_range&) {
    return bad("a numeric option is out of range");
  }
  return bad("unknown command " + cmd);
}
