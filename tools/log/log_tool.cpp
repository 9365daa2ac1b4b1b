#include "tools/log/log_tool.hpp"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <iomanip>
#include <map>
#include <memory>
#include <sstream>
#include <thread>

#include <fastdds/rtps/common/SerializedPayload.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "nao.h"
#include "nao_reflect.hpp"
#include "services/logger/cdr_image.hpp"
#include "services/logger/log_reader.hpp"
#include "services/logger/raw_dds.hpp"
#include "services/logger/thumbnail.hpp"
#include "services/runtime/participant.hpp"
#include "services/runtime/topics.hpp"
#include "tools/log/cdr_decode.hpp"
#include "tools/log/mcap_writer.hpp"
#include "tools/log/progress.hpp"
#include "tools/log/schema.hpp"

namespace naostack::logtool {

using logger::LogReader;
using logger::Record;

namespace {

std::unique_ptr<LogReader> open_log(const std::string& file, std::ostream& err)
{
  try {
    return std::make_unique<LogReader>(file);
  } catch (const logger::LogError& e) {
    err << "naostack-log: " << file << ": " << e.what() << "\n";
    return nullptr;
  }
}

void report_issues(const LogReader& r, std::ostream& err)
{
  for (const auto& i : r.issues()) err << "naostack-log: warning: " << i.message << "\n";
}

// Deserializes a record with the generated type; false on malformed CDR.
template <class T> bool decode(const std::string& type, const Record& rec, T& out)
{
  return decode_cdr(type, rec.cdr, rec.header.length, out);
}

std::string human_bytes(double b)
{
  const char* unit[] = {"B", "KiB", "MiB", "GiB"};
  int u = 0;
  while (b >= 1024 && u < 3) {
    b /= 1024;
    ++u;
  }
  std::ostringstream s;
  s << std::fixed << std::setprecision(u ? 1 : 0) << b << " " << unit[u];
  return s.str();
}

std::string utc(uint64_t wall_ns)
{
  const std::time_t t = static_cast<std::time_t>(wall_ns / 1000000000ull);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char b[32];
  std::strftime(b, sizeof b, "%Y-%m-%d %H:%M:%S UTC", &tm);
  return b;
}

}  // namespace

int info(const InfoOptions& o, std::ostream& out, std::ostream& err)
{
  auto r = open_log(o.file, err);
  if (!r) return 1;
  const auto& h = r->header();
  struct Stat {
    uint64_t count = 0, bytes = 0, first = 0, last = 0, full_images = 0;
  };
  std::map<uint16_t, Stat> st;
  std::vector<logger::TopicCounts> counts;
  std::vector<std::pair<uint64_t, std::string>> events;
  uint64_t first = 0, last = 0, records = 0, raw = 0;
  Progress bar("reading", r->file_size());
  while (r->next_block()) {
    raw += r->block().raw_bytes;
    for (const auto& rec : r->records()) {
      const auto t = rec.header.topic;
      if (t == logger::kStatsTopic) {
        uint64_t s;
        logger::decode_stats(rec.cdr, rec.header.length, s, counts);
        continue;
      }
      if (t == logger::kEventTopic) {
        events.emplace_back(rec.header.receive_ns,
                            std::string(reinterpret_cast<const char*>(rec.cdr), rec.header.length));
        continue;
      }
      auto& s = st[t];
      if (!s.count) s.first = rec.header.receive_ns;
      s.last = rec.header.receive_ns;
      s.count++;
      s.bytes += rec.header.length;
      if (rec.header.flags & logger::kFlagFullImage) s.full_images++;
      if (!first) first = rec.header.receive_ns;
      last = std::max(last, rec.header.receive_ns);
      records++;
    }
    bar.update(r->block_offset());
  }
  bar.done();
  const double duration = last > first ? (last - first) * 1e-9 : 0.0;
  out << "file:        " << o.file << " (" << human_bytes(static_cast<double>(r->file_size())) << ")\n";
  out << "format:      naostack log v" << h.version << "\n";
  out << "robot:       " << h.robot << "\n";
  out << "build:       " << h.build << "\n";
  out << "config hash: " << h.config_hash << "\n";
  out << "IDL sha256:  " << h.idl_hash << " (" << h.idl_text.size() << " bytes of IDL in the header)\n";
  out << "started:     " << utc(h.start_wall_ns) << "\n";
  out << "duration:    " << std::fixed << std::setprecision(2) << duration << " s\n";
  out << "records:     " << records << " in " << r->good_blocks() << " blocks, "
      << human_bytes(static_cast<double>(raw)) << " uncompressed, compression " << std::setprecision(2)
      << (r->file_size() ? static_cast<double>(raw) / static_cast<double>(r->file_size()) : 0.0) << "x\n";
  out << "\n"
      << std::left << std::setw(24) << "topic" << std::setw(22) << "type" << std::right << std::setw(9) << "count"
      << std::setw(10) << "rate_hz" << std::setw(12) << "bytes" << std::setw(10) << "received" << std::setw(9)
      << "dropped"
      << "\n";
  for (size_t i = 0; i < h.topics.size(); ++i) {
    const auto& s = st[static_cast<uint16_t>(i)];
    const double span = s.last > s.first ? (s.last - s.first) * 1e-9 : 0.0;
    out << std::left << std::setw(24) << h.topics[i].name << std::setw(22) << h.topics[i].type << std::right
        << std::setw(9) << s.count << std::setw(10) << std::setprecision(1)
        << (span > 0 && s.count > 1 ? (s.count - 1) / span : 0.0) << std::setw(12)
        << human_bytes(static_cast<double>(s.bytes));
    if (i < counts.size())
      out << std::setw(10) << counts[i].received << std::setw(9) << counts[i].dropped;
    else
      out << std::setw(10) << "-" << std::setw(9) << "-";
    if (s.full_images) out << "  (" << s.full_images << " full images)";
    out << "\n";
  }
  uint64_t dropped = 0;
  for (const auto& c : counts) dropped += c.dropped;
  out << "\ndrops:       " << dropped << (counts.empty() ? " (no counters logged)" : "") << "\n";
  if (o.events && !events.empty()) {
    out << "events:\n";
    for (size_t i = 0; i < events.size() && i < 50; ++i) {
      out << "  " << std::setprecision(3) << (events[i].first - h.start_mono_ns) * 1e-9 << " s  " << events[i].second
          << "\n";
    }
  }
  if (r->skipped_blocks() || r->truncated()) {
    out << "damage:      " << r->skipped_blocks() << " corrupt blocks skipped, " << r->truncated_bytes()
        << " bytes cut at the end\n";
  } else {
    out << "damage:      none\n";
  }
  report_issues(*r, err);
  return 0;
}

namespace {

// One thumbnail shown at the camera frame's aspect (a thumbnail pixel is 16x8 camera pixels).
cv::Mat thumbnail_to_bgr(const uint8_t* px_bytes, int w, int h, int out_w)
{
  cv::Mat ycrcb(h, w, CV_8UC3);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      uint16_t p;
      std::memcpy(&p, px_bytes + 2 * (y * w + x), 2);
      uint8_t Y, Cb, Cr;
      logger::unpack655(p, Y, Cb, Cr);
      ycrcb.at<cv::Vec3b>(y, x) = cv::Vec3b(Y, Cr, Cb);
    }
  }
  cv::Mat bgr, big;
  cv::cvtColor(ycrcb, bgr, cv::COLOR_YCrCb2BGR);
  // The thumbnail stands for w*2*block_x camera pixels across and h*block_y down: with the
  // paper's 8x8 blocks, 40x60 -> 640x480, i.e. 4:3, pixels twice as wide as high.
  const int out_h = out_w * 3 / 4;
  cv::resize(bgr, big, cv::Size(out_w, out_h), 0, 0, cv::INTER_NEAREST);
  return big;
}

struct Perception {
  std::vector<cv::Point2f> hull;
  std::vector<std::pair<cv::Point2f, float>> obstacles;  // foot point, width_m
  bool has_boundary = false, has_obstacles = false;
};

}  // namespace

int export_images(const ExportOptions& o, std::ostream& out, std::ostream& err)
{
  auto r = open_log(o.file, err);
  if (!r) return 1;
  if (o.out_dir.empty() && o.video.empty()) {
    err << "naostack-log export: give --out DIR and/or --video FILE.avi\n";
    return 2;
  }
  std::error_code ec;
  if (!o.out_dir.empty()) std::filesystem::create_directories(o.out_dir, ec);
  std::map<std::string, uint16_t> ids;
  for (size_t i = 0; i < r->header().topics.size(); ++i) ids[r->header().topics[i].name] = static_cast<uint16_t>(i);
  if (!ids.count(topics::thumbnail.name)) {
    err << "naostack-log export: " << o.file << " has no thumbnails\n";
    return 1;
  }
  // Pass 1: what was perceived in each image (perception arrives after its image).
  std::map<std::pair<int, uint64_t>, Perception> seen;
  if (o.overlays) {
    Progress bar("perception", r->file_size());
    auto fb = std::make_unique<nao::FieldBoundary>();
    auto vo = std::make_unique<nao::VisualObstacles>();
    while (r->next_block()) {
      for (const auto& rec : r->records()) {
        const auto& name = r->topic_name(rec.header.topic);
        if (name == topics::field_boundary.name && decode("nao::FieldBoundary", rec, *fb)) {
          auto& p = seen[{fb->camera(), fb->image_stamp_ns()}];
          p.has_boundary = fb->valid();
          p.hull.clear();
          for (const auto& q : fb->hull_image()) p.hull.emplace_back(q.x(), q.y());
        } else if (name == topics::visual_obstacles.name && decode("nao::VisualObstacles", rec, *vo)) {
          auto& p = seen[{vo->camera(), vo->image_stamp_ns()}];
          p.has_obstacles = true;
          p.obstacles.clear();
          for (const auto& ob : vo->obstacles()) {
            p.obstacles.emplace_back(cv::Point2f(ob.foot_image().x(), ob.foot_image().y()), ob.width_m());
          }
        }
      }
      bar.update(r->block_offset());
    }
    r = open_log(o.file, err);
  }
  cv::VideoWriter video;
  const int out_w = o.width;
  const int out_h = out_w * 3 / 4;
  if (!o.video.empty()) {
    video.open(o.video, cv::CAP_OPENCV_MJPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), o.video_fps,
               cv::Size(out_w, out_h));
    if (!video.isOpened()) {
      err << "naostack-log export: cannot write video " << o.video << " (OpenCV MJPG/AVI encoder)\n";
      return 1;
    }
  }
  const uint16_t thumb_id = ids[topics::thumbnail.name];
  size_t frames = 0, with_overlay = 0;
  Progress bar("export", r->file_size());
  bool stop = false;
  while (!stop && r->next_block()) {
    for (const auto& rec : r->records()) {
      if (rec.header.topic != thumb_id) continue;
      logger::ThumbnailMeta m;
      const uint8_t* px = nullptr;
      size_t n = 0;
      if (!logger::parse_thumbnail_cdr(rec.cdr, rec.header.length, m, px, n)) {
        err << "naostack-log export: malformed thumbnail record in the block at byte " << r->block_offset() << "\n";
        continue;
      }
      if (o.camera >= 0 && m.camera != o.camera) continue;
      cv::Mat img = thumbnail_to_bgr(px, m.width, m.height, out_w);
      // Camera frame size the thumbnail stands for: 640x480 with the paper's blocks.
      const double sx = static_cast<double>(out_w) / 640.0, sy = static_cast<double>(out_h) / 480.0;
      if (o.overlays) {
        auto it = seen.find({m.camera, m.image_stamp_ns});
        if (it != seen.end()) {
          with_overlay++;
          const auto& p = it->second;
          std::vector<cv::Point> hull;
          for (const auto& q : p.hull) hull.emplace_back(static_cast<int>(q.x * sx), static_cast<int>(q.y * sy));
          if (hull.size() >= 2) cv::polylines(img, hull, false, cv::Scalar(0, 255, 255), 2, cv::LINE_AA);
          for (const auto& [foot, width] : p.obstacles) {
            const cv::Point c(static_cast<int>(foot.x * sx), static_cast<int>(foot.y * sy));
            cv::circle(img, c, 6, cv::Scalar(0, 0, 255), 2, cv::LINE_AA);
            std::ostringstream s;
            s << std::fixed << std::setprecision(2) << width << " m";
            cv::putText(img, s.str(), c + cv::Point(8, -8), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 255), 1);
          }
        }
      }
      std::ostringstream label;
      label << (m.camera == 0 ? "upper" : "lower") << " " << std::fixed << std::setprecision(3)
            << (rec.header.receive_ns - r->header().start_mono_ns) * 1e-9 << " s";
      cv::putText(img, label.str(), cv::Point(6, 16), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(255, 255, 255), 1);
      if (!o.out_dir.empty()) {
        std::ostringstream name;
        name << (m.camera == 0 ? "upper" : "lower") << "_" << std::setw(6) << std::setfill('0') << frames << ".png";
        const auto path = (std::filesystem::path(o.out_dir) / name.str()).string();
        if (!cv::imwrite(path, img)) {
          err << "naostack-log export: cannot write " << path << "\n";
          return 1;
        }
      }
      if (video.isOpened()) video.write(img);
      ++frames;
      if (o.max_frames && frames >= o.max_frames) {
        stop = true;
        break;
      }
    }
    bar.update(r->block_offset());
  }
  bar.done();
  out << "exported " << frames << " frames (" << with_overlay << " with perception overlays)";
  if (!o.out_dir.empty()) out << " to " << o.out_dir;
  if (!o.video.empty()) out << ", video " << o.video;
  out << "\n";
  report_issues(*r, err);
  return 0;
}

int replay(const ReplayOptions& o, std::ostream& out, std::ostream& err)
{
  auto r = open_log(o.file, err);
  if (!r) return 1;
  const auto& h = r->header();
  runtime::ParticipantOptions po;
  po.profile = o.profile;
  po.domain = o.domain;
  po.robot = o.robot.empty() ? h.robot : o.robot;
  po.name = "naostack-log-replay";
  std::unique_ptr<runtime::Participant> participant;
  std::unique_ptr<logger::RawParticipant> raw;
  std::vector<eprosima::fastdds::dds::DataWriter*> writers(h.topics.size(), nullptr);
  try {
    participant = std::make_unique<runtime::Participant>(po);
    raw = std::make_unique<logger::RawParticipant>(participant->dds(), "naostack-log-replay@" + po.robot, po.robot);
    for (size_t i = 0; i < h.topics.size(); ++i) {
      const auto& t = h.topics[i];
      if (!o.topics.empty() && std::find(o.topics.begin(), o.topics.end(), t.name) == o.topics.end()) continue;
      const auto* spec = topics::find(t.name);
      writers[i] = raw->add_writer(t.name, t.type, spec ? spec->profile : "realtime");
    }
  } catch (const std::exception& e) {
    err << "naostack-log replay: " << e.what() << "\n";
    return 1;
  }
  std::this_thread::sleep_for(std::chrono::duration<double>(o.wait_s));
  uint64_t log_t0 = 0, sent = 0, failed = 0;
  const auto t0 = std::chrono::steady_clock::now();
  Progress bar("replay", r->file_size());
  while (r->next_block()) {
    for (const auto& rec : r->records()) {
      if (rec.header.topic >= writers.size() || !writers[rec.header.topic]) continue;
      if (!log_t0) log_t0 = rec.header.receive_ns;
      if (o.rate > 0) {
        const double dt = static_cast<double>(rec.header.receive_ns - log_t0) * 1e-9 / o.rate;
        std::this_thread::sleep_until(
            t0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(dt)));
      }
      if (logger::RawParticipant::write(writers[rec.header.topic], rec.cdr, rec.header.length))
        sent++;
      else
        failed++;
    }
    bar.update(r->block_offset());
  }
  bar.done();
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out << "replayed " << sent << " samples in " << std::fixed << std::setprecision(2) << took << " s";
  if (failed) out << " (" << failed << " refused by DDS)";
  out << "\n";
  report_issues(*r, err);
  raw.reset();
  return failed ? 1 : 0;
}

int to_mcap(const McapOptions& o, std::ostream& out, std::ostream& err)
{
  auto r = open_log(o.file, err);
  if (!r) return 1;
  const auto& h = r->header();
  try {
    McapWriter w(o.out, o.zstd ? McapWriter::Compression::zstd : McapWriter::Compression::none, o.chunk_kb * 1024);
    std::map<std::string, uint16_t> schema_of;
    std::vector<uint16_t> channel(h.topics.size());
    for (size_t i = 0; i < h.topics.size(); ++i) {
      const auto& t = h.topics[i];
      if (!schema_of.count(t.type)) {
        const auto s = topic_schema(t.type, h.idl_text);
        schema_of[t.type] = w.add_schema(s.name, s.encoding, s.data);
      }
      channel[i] =
          w.add_channel(schema_of[t.type], t.name, kMessageEncoding, {{"qos_profile", t.profile}, {"robot", h.robot}});
    }
    std::vector<uint32_t> seq(h.topics.size(), 0);
    Progress bar("mcap", r->file_size());
    while (r->next_block()) {
      for (const auto& rec : r->records()) {
        const auto t = rec.header.topic;
        if (t >= h.topics.size()) continue;  // the logger's own records
        const uint64_t log_time = log_time_ns(h, rec.header.receive_ns);
        w.write(channel[t], ++seq[t], log_time, rec.header.source_ns ? rec.header.source_ns : log_time, rec.cdr,
                rec.header.length);
      }
      bar.update(r->block_offset());
    }
    bar.done();
    w.close();
    out << "wrote " << w.messages() << " messages in " << w.chunks() << " chunks ("
        << (o.zstd ? "zstd" : "uncompressed") << ") to " << o.out << "\n";
  } catch (const std::exception& e) {
    err << "naostack-log mcap: " << e.what() << "\n";
    return 1;
  }
  report_issues(*r, err);
  return 0;
}

}  // namespace naostack::logtool
