#include "services/logger/node.hpp"

#include <algorithm>
#include <atomic>
#include <ctime>
#include <filesystem>

#include "services/logger/cdr_image.hpp"
#include "services/logger/idl_text.hpp"
#include "services/logger/thumbnail.hpp"

#ifndef NAOSTACK_GIT_HASH
#define NAOSTACK_GIT_HASH "unknown"
#endif

namespace naostack::logger {

using runtime::now_ns;

// One logged topic: the received payload goes straight into the ring.
struct TopicTap : RawSink {
  LoggerCore& core;
  uint16_t id;
  LoggerCore::Pending pending;
  bool has_pending = false;
  TopicTap(LoggerCore& c, uint16_t i) : core(c), id(i) {}
  void on_payload(const uint8_t* data, uint32_t size) override
  {
    if (has_pending) core.abandon(pending);
    has_pending = core.begin(id, size, 0, now_ns(), pending);
    if (has_pending) std::memcpy(pending.cdr, data, size);
  }
  void on_taken(bool valid, const eprosima::fastdds::dds::SampleInfo& info) override
  {
    if (!has_pending) return;
    has_pending = false;
    if (valid)
      core.finish(pending, static_cast<uint64_t>(info.source_timestamp.to_ns()));
    else
      core.abandon(pending);
  }
};

// One camera: the thumbnail is made from the payload where it lies (§4.2), logged under
// nao/thumbnail; a full image too when it is due.
struct CameraTap : RawSink {
  LoggerNode& node;
  LoggerCore& core;
  uint16_t camera_id, thumb_id;
  int block_x, block_y;
  uint64_t full_period_ns;
  uint64_t last_full_ns = 0;
  std::unique_ptr<Thumbnailer> thumbnailer;
  std::unique_ptr<uint16_t[]> px;
  size_t px_cap;
  ThumbnailMeta meta;
  bool have_thumb = false;
  uint32_t frame_w = 640, frame_h = 480;
  uint64_t receive_ns = 0;
  uint32_t seq = 0;
  LoggerCore::Pending full;
  bool has_full = false;
  std::atomic<uint64_t> bad_frames{0};
  CameraTap(LoggerNode& n, LoggerCore& c, uint16_t cam, uint16_t thumb, int bx, int by, double full_hz)
      : node(n), core(c), camera_id(cam), thumb_id(thumb), block_x(bx), block_y(by),
        full_period_ns(full_hz > 0 ? static_cast<uint64_t>(1e9 / full_hz) : 0), px_cap(kMaxThumbnailPixels)
  {
    px.reset(new uint16_t[px_cap]);
    thumbnailer = std::make_unique<Thumbnailer>(640, 480, bx, by);
  }
  void on_payload(const uint8_t* data, uint32_t size) override
  {
    if (has_full) core.abandon(full);
    has_full = false;
    have_thumb = false;
    receive_ns = now_ns();
    CameraImageView v;
    const char* why = nullptr;
    if (!parse_camera_image(data, size, v, &why)) {
      bad_frames++;
      return;
    }
    if (v.width != frame_w || v.height != frame_h) {
      // A new resolution (1280x960): the only allocation, once per change.
      try {
        // parse_camera_image bounds both by the data array: they fit an int.
        thumbnailer =
            std::make_unique<Thumbnailer>(static_cast<int>(v.width), static_cast<int>(v.height), block_x, block_y);
        frame_w = v.width;
        frame_h = v.height;
      } catch (const std::invalid_argument&) {
        bad_frames++;
        return;
      }
    }
    if (thumbnailer->pixels() > px_cap) {
      bad_frames++;
      return;
    }
    thumbnailer->make(v.data, static_cast<size_t>(v.width) * 2, px.get());
    meta.stamp_ns = v.stamp_ns;
    meta.image_stamp_ns = v.stamp_ns;
    meta.camera = static_cast<uint8_t>(v.camera);
    meta.width = static_cast<uint16_t>(thumbnailer->width());
    meta.height = static_cast<uint16_t>(thumbnailer->height());
    have_thumb = true;
    if (full_period_ns && receive_ns - last_full_ns >= full_period_ns) {
      has_full = core.begin(camera_id, size, kFlagFullImage, receive_ns, full);
      if (has_full) {
        std::memcpy(full.cdr, data, size);
        last_full_ns = receive_ns;
      }
    }
  }
  void on_taken(bool valid, const eprosima::fastdds::dds::SampleInfo& info) override
  {
    const uint64_t src = static_cast<uint64_t>(info.source_timestamp.to_ns());
    if (has_full) {
      if (valid)
        core.finish(full, src);
      else
        core.abandon(full);
      has_full = false;
    }
    if (!valid || !have_thumb) return;
    have_thumb = false;
    meta.seq = ++seq;
    const size_t n = thumbnailer->pixels();
    LoggerCore::Pending p;
    if (core.begin(thumb_id, static_cast<uint32_t>(thumbnail_cdr_bytes(n)), 0, receive_ns, p)) {
      write_thumbnail_cdr(p.cdr, thumbnail_cdr_bytes(n), meta, px.get(), n);
      core.finish(p, src);
    }
    node.publish_thumbnail(meta, px.get(), n);
  }
};

namespace {

const char* const kStateNames[] = {"initial", "ready", "set", "playing", "finished", "standby"};

std::string utc_stamp()
{
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char b[32];
  std::strftime(b, sizeof b, "%Y%m%d-%H%M%S", &tm);
  return b;
}

uint64_t wall_ns()
{
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<uint64_t>(ts.tv_sec) * 1000000000ull + static_cast<uint64_t>(ts.tv_nsec);
}

// The index of a game state name in kStateNames, -1 if it is none.
int state_index(const std::string& name)
{
  const auto* it =
      std::find_if(std::begin(kStateNames), std::end(kStateNames), [&](const char* n) { return name == n; });
  return it == std::end(kStateNames) ? -1 : static_cast<int>(it - std::begin(kStateNames));
}

bool is_camera_topic(const std::string& name)
{
  const auto* spec = topics::find(name);
  return spec && std::string(spec->type) == "nao::CameraImage";
}

}  // namespace

const runtime::ParamTable<NodeParams>& node_table()
{
  using runtime::at_least;
  using runtime::in;
  static const auto thumbnail =
      runtime::ParamTable<ThumbnailParams>()
          .number("block_x", &ThumbnailParams::block_x, in(1, 257), "macro-pixels",
                  "thumbnail block width (§4.2: blocks of 8x8 macro-pixels, 16x8 camera pixels)")
          .number("block_y", &ThumbnailParams::block_y, in(1, 257), "macro-pixels", "thumbnail block height")
          .number("publish_hz", &ThumbnailParams::publish_hz, at_least(0), "Hz",
                  "nao/thumbnail for the monitor (DESIGN.md §4: 2-10 Hz); 0: off")
          .rule("block_x", [](const ThumbnailParams& t) {
            return t.block_x * t.block_y * 255 <= 65535 ? "" : "thumbnail blocks must be 1..257 macro-pixels in all";
          });
  static const auto t =
      runtime::ParamTable<NodeParams>()
          .nested("", &NodeParams::core, options_table())
          .text("directory", &NodeParams::directory, {}, "where log files go (on the robot: the data partition)")
          .text("file", &NodeParams::file, {},
                "fixed file name (absolute, or inside directory); \"\": <robot>_<UTC time>.nlog")
          .text("reader_profile", &NodeParams::reader_profile, {},
                "QoS profile of the logged topics' readers: best effort, matches every writer (DESIGN.md §5)", true)
          .texts("topics", &NodeParams::topics, 0, 64,
                 "topics logged as they arrive (DESIGN.md §4); nao/thumbnail and nao/logger_status are skipped")
          .texts("cameras", &NodeParams::cameras, 0, 2, "camera topics, logged as thumbnails (§4.2)")
          .nested("thumbnail.", &NodeParams::thumbnail, thumbnail)
          .number("full_image_hz", &NodeParams::full_image_hz, at_least(0), "Hz",
                  "full camera images as well, per camera; 0: thumbnails only")
          .flag("game_state.gate", &NodeParams::gate, "once game/state is heard, log only in game_state.log_states")
          .texts("game_state.log_states", &NodeParams::log_states, 0, 6,
                 "game states logged in: initial, ready, set, playing, finished, standby")
          .rule("game_state.log_states",
                [](const NodeParams& p) -> std::string {
                  for (const auto& s : p.log_states) {
                    if (state_index(s) < 0) {
                      return "unknown state '" + s + "' (initial, ready, set, playing, finished, standby)";
                    }
                  }
                  return "";
                })
          .rule("max_record_kb",
                [](const NodeParams& p) {
                  return p.core.max_record_bytes() >= kCameraImageCdrBytes || p.full_image_hz <= 0
                             ? ""
                             : "full images (" + std::to_string(kCameraImageCdrBytes) + " bytes) do not fit";
                })
          .rule("topics",
                [](const NodeParams& p) -> std::string {
                  for (const auto& t : p.topics) {
                    if (t == topics::thumbnail.name || t == topics::logger_status.name) continue;
                    if (!topics::find(t)) {
                      return "topic '" + t + "' is not in the topic table (services/runtime/topics.hpp)";
                    }
                    if (is_camera_topic(t)) return "camera topic " + t + " belongs in 'cameras' (logged as thumbnails)";
                  }
                  return "";
                })
          .rule("cameras", [](const NodeParams& p) -> std::string {
            for (const auto& c : p.cameras) {
              if (!is_camera_topic(c)) return "'" + c + "' is not a camera topic";
            }
            return "";
          });
  return t;
}

LoggerNode::LoggerNode(runtime::NodeContext& ctx) : Node(ctx), p_(declare(node_table()))
{
  for (const auto& s : p_.log_states) log_states_.push_back(state_index(s));
  thumb_period_ns_ = p_.thumbnail.publish_hz > 0 ? static_cast<uint64_t>(1e9 / p_.thumbnail.publish_hz) : 0;

  // The topic table of the log: configured topics, the cameras, and nao/thumbnail.
  FileHeader h;
  std::vector<uint16_t> plain_ids, camera_ids;
  uint16_t thumb_id = 0;
  // The log's file, core and writer thread first: game/state (latched) may arrive at once.
  if (!describing()) {
    h.robot = robot();
    h.build = NAOSTACK_GIT_HASH;
    h.config_hash = params().hash();
    h.idl_hash = idl_sha256();
    h.idl_text = idl_text();
    h.start_wall_ns = wall_ns();
    h.start_mono_ns = now_ns();
    auto add_topic = [&](const std::string& name) -> uint16_t {
      for (size_t i = 0; i < h.topics.size(); ++i) {
        if (h.topics[i].name == name) return static_cast<uint16_t>(i);
      }
      const auto* spec = topics::find(name);  // node_table() checked that it is in the table
      h.topics.push_back({spec->name, spec->type, p_.reader_profile});
      return static_cast<uint16_t>(h.topics.size() - 1);
    };
    for (const auto& t : p_.topics) {
      // Our own outputs are logged from the inside (thumbnails of every frame), not read back.
      if (t == topics::thumbnail.name || t == topics::logger_status.name) continue;
      plain_ids.push_back(add_topic(t));
    }
    for (const auto& c : p_.cameras) camera_ids.push_back(add_topic(c));
    thumb_id = p_.cameras.empty() ? 0 : add_topic(topics::thumbnail.name);

    const std::string& directory = p_.directory;
    const std::string& file = p_.file;
    file_ =
        file.empty()
            ? (std::filesystem::path(directory) / (robot() + "_" + (stamp_ = utc_stamp()) + ".nlog")).string()
            : (std::filesystem::path(file).is_absolute() ? file : (std::filesystem::path(directory) / file).string());
    LoggerOptions o = p_.core;
    o.file = file_;
    std::error_code ec;
    std::filesystem::create_directories(std::filesystem::path(file_).parent_path(), ec);

    core_ = std::make_unique<LoggerCore>(o, h);
    if (!core_->start()) diag(runtime::Severity::error, "not_logging", "not logging: " + core_->stats().error);
    core_->log_event("logging started: " + file_, now_ns());
  }
  // Files it names itself carry the player number too (<robot>_p<N>_<stamp>.nlog), renamed when
  // the robot's identity arrives or changes (a replacement mid-game keeps one file).
  follow_identity([this] { name_after_identity(); });

  thumb_msg_.pixels().reserve(kMaxThumbnailPixels);
  if (!p_.cameras.empty()) thumb_pub_ = &publish(topics::thumbnail);
  status_pub_ = &publish(topics::logger_status);
  if (p_.gate) subscribe(topics::game_state, [this](const nao::GameState& gs) { on_game_state(gs); });
  every(
      std::chrono::seconds(1), [this] { publish_status(); }, "nao/logger_status: buffer, bytes, drops, file");
  // The logged topics are read by raw readers on a participant of the logger's own (raw_dds.hpp),
  // not through Node endpoints; declared as inputs all the same.
  for (const auto& t : p_.topics) {
    if (t == topics::thumbnail.name || t == topics::logger_status.name) continue;
    declare_input(t, topics::find(t)->type, p_.reader_profile);
  }
  for (const auto& c : p_.cameras) declare_input(c, topics::find(c)->type, p_.reader_profile);
  if (describing()) return;  // no file, no writer thread, no raw participant

  raw_ = std::make_unique<RawParticipant>(participant().dds(), "logger-raw@" + robot(), robot());
  for (size_t k = 0; k < plain_ids.size(); ++k) {
    auto tap = std::make_unique<TopicTap>(*core_, plain_ids[k]);
    raw_->add_reader(h.topics[plain_ids[k]].name, h.topics[plain_ids[k]].type, p_.reader_profile, *tap);
    taps_.push_back(std::move(tap));
  }
  for (size_t k = 0; k < camera_ids.size(); ++k) {
    auto tap = std::make_unique<CameraTap>(*this, *core_, camera_ids[k], thumb_id, p_.thumbnail.block_x,
                                           p_.thumbnail.block_y, p_.full_image_hz);
    raw_->add_reader(h.topics[camera_ids[k]].name, h.topics[camera_ids[k]].type, p_.reader_profile, *tap);
    taps_.push_back(std::move(tap));
  }
}

LoggerNode::~LoggerNode()
{
  shutdown();
}

void LoggerNode::on_shutdown()
{
  if (raw_) raw_->close();  // no sink runs after this
  if (core_) {
    core_->log_event("logging stopped (shutdown)", now_ns());
    core_->stop();
  }
}

void LoggerNode::on_game_state(const nao::GameState& gs)
{
  if (!core_) return;  // describing: no log
  const int state = gs.state();
  const bool on = std::find(log_states_.begin(), log_states_.end(), state) != log_states_.end();
  if (state != last_state_) {
    const std::string name = state >= 0 && state < 6 ? kStateNames[state] : std::to_string(state);
    core_->log_event(std::string("game state ") + name + (on ? ": logging" : ": paused"), now_ns());
    last_state_ = state;
  }
  core_->set_enabled(on);
}

void LoggerNode::publish_thumbnail(const ThumbnailMeta& meta, const uint16_t* px, size_t n)
{
  if (!thumb_pub_ || !thumb_period_ns_) return;
  std::unique_lock lock(thumb_mu_, std::try_to_lock);
  if (!lock.owns_lock()) return;
  const uint64_t now = now_ns();
  if (now - last_thumb_ns_ < thumb_period_ns_) return;
  last_thumb_ns_ = now;
  thumb_msg_.header().stamp_ns(meta.stamp_ns);
  thumb_msg_.image_stamp_ns(meta.image_stamp_ns);
  thumb_msg_.camera(meta.camera);
  thumb_msg_.width(meta.width);
  thumb_msg_.height(meta.height);
  thumb_msg_.pixels().assign(px, px + n);  // capacity reserved: no allocation
  thumb_pub_->publish(thumb_msg_);
}

void LoggerNode::name_after_identity()
{
  if (!core_ || stamp_.empty()) return;
  const int player = identity().player_number;
  const std::string name =
      robot() + (player > 0 ? "_p" + std::to_string(player) : std::string()) + "_" + stamp_ + ".nlog";
  const std::string to = (std::filesystem::path(file_).parent_path() / name).string();
  if (to == file_) return;
  std::string error;
  if (!core_->rename_file(to, error)) {
    diag(runtime::Severity::error, "rename", error);
    return;
  }
  core_->log_event("identity " + identity().source + ": file renamed from " + file_ + " to " + to, now_ns());
  file_ = to;
}

void LoggerNode::publish_status()
{
  const auto s = core_->stats();
  nao::LoggerStatus m;
  m.logging(s.logging);
  m.buffer_bytes(s.buffer_bytes);
  m.buffer_used_bytes(s.buffer_used);
  m.bytes_received(s.bytes_received);
  m.bytes_written(s.bytes_written);
  m.compression_ratio(static_cast<float>(s.compression_ratio));
  m.records_written(s.records_written);
  m.dropped_records(s.dropped);
  m.file(s.file.substr(0, 128));
  std::string err = s.error;
  if (err.empty() && !s.enabled) err = "paused by game state";
  m.error(err.substr(0, 256));
  status_pub_->publish(m);
}

}  // namespace naostack::logger
