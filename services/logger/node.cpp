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

}  // namespace

LoggerNode::LoggerNode(runtime::NodeContext& ctx) : Node(ctx)
{
  const std::string origin = params().origin();
  auto bad = [&](const std::string& key, const std::string& what) { return runtime::ParamError(origin, key, what); };

  LoggerOptions o;
  const auto directory = param<std::string>("directory");
  const auto file = param<std::string>("file");
  o.buffer_bytes = static_cast<size_t>(param<double>("buffer_mb") * 1024 * 1024);
  o.block_bytes = static_cast<size_t>(param<double>("block_kb") * 1024);
  o.max_record_bytes = static_cast<size_t>(param<double>("max_record_kb") * 1024);
  o.flush_interval_s = param<double>("flush_interval_s");
  o.sync_interval_s = param<double>("sync_interval_s");
  o.stats_interval_s = param<double>("stats_interval_s");
  o.throttle_bytes_per_s = param<double>("throttle_mbps") * 1e6;
  o.idle_priority = param<bool>("idle_priority");
  const auto reader_profile = param<std::string>("reader_profile");
  const auto topic_names = param<std::vector<std::string>>("topics");
  const auto cameras = param<std::vector<std::string>>("cameras");
  const int block_x = param<int>("thumbnail.block_x");
  const int block_y = param<int>("thumbnail.block_y");
  const double publish_hz = param<double>("thumbnail.publish_hz");
  const double full_hz = param<double>("full_image_hz");
  gate_ = param<bool>("game_state.gate");
  for (const auto& s : param<std::vector<std::string>>("game_state.log_states")) {
    const auto* it =
        std::find_if(std::begin(kStateNames), std::end(kStateNames), [&](const char* n) { return s == n; });
    if (it == std::end(kStateNames)) {
      throw bad("game_state.log_states", "unknown state '" + s + "' (initial, ready, set, playing, finished, standby)");
    }
    log_states_.push_back(static_cast<int>(it - std::begin(kStateNames)));
  }
  if (o.buffer_bytes < (1u << 16)) throw bad("buffer_mb", "buffer must be at least 64 KiB");
  if (o.block_bytes < 1024) throw bad("block_kb", "blocks must be at least 1 KiB");
  if (o.max_record_bytes < kCameraImageCdrBytes && full_hz > 0) {
    throw bad("max_record_kb", "full images (" + std::to_string(kCameraImageCdrBytes) + " bytes) do not fit");
  }
  if (block_x <= 0 || block_y <= 0 || block_x * block_y * 255 > 65535) {
    throw bad("thumbnail.block_x", "thumbnail blocks must be 1..257 macro-pixels in all");
  }
  thumb_period_ns_ = publish_hz > 0 ? static_cast<uint64_t>(1e9 / publish_hz) : 0;

  // The topic table of the log: configured topics, the cameras, and nao/thumbnail.
  FileHeader h;
  h.robot = robot();
  h.build = NAOSTACK_GIT_HASH;
  h.config_hash = params().hash();
  h.idl_hash = idl_sha256();
  h.idl_text = idl_text();
  h.start_wall_ns = wall_ns();
  h.start_mono_ns = now_ns();
  auto add_topic = [&](const std::string& name, const char* key) -> uint16_t {
    for (size_t i = 0; i < h.topics.size(); ++i) {
      if (h.topics[i].name == name) return static_cast<uint16_t>(i);
    }
    const auto* spec = topics::find(name);
    if (!spec) throw bad(key, "topic '" + name + "' is not in the topic table (services/runtime/topics.hpp)");
    h.topics.push_back({spec->name, spec->type, reader_profile});
    return static_cast<uint16_t>(h.topics.size() - 1);
  };
  std::vector<uint16_t> plain_ids, camera_ids;
  for (const auto& t : topic_names) {
    // Our own outputs are logged from the inside (thumbnails of every frame), not read back.
    if (t == topics::thumbnail || t == topics::logger_status) continue;
    if (topics::find(t) && std::string(topics::find(t)->type) == "nao::CameraImage") {
      throw bad("topics", "camera topic " + t + " belongs in 'cameras' (logged as thumbnails)");
    }
    plain_ids.push_back(add_topic(t, "topics"));
  }
  for (const auto& c : cameras) {
    const auto* spec = topics::find(c);
    if (!spec || std::string(spec->type) != "nao::CameraImage")
      throw bad("cameras", "'" + c + "' is not a camera topic");
    camera_ids.push_back(add_topic(c, "cameras"));
  }
  const uint16_t thumb_id = cameras.empty() ? 0 : add_topic(topics::thumbnail, "cameras");

  file_ = file.empty()
              ? (std::filesystem::path(directory) / (robot() + "_" + utc_stamp() + ".nlog")).string()
              : (std::filesystem::path(file).is_absolute() ? file : (std::filesystem::path(directory) / file).string());
  o.file = file_;
  std::error_code ec;
  std::filesystem::create_directories(std::filesystem::path(file_).parent_path(), ec);

  core_ = std::make_unique<LoggerCore>(o, h);
  if (!core_->start()) {
    participant().events().report("logger: not logging: " + core_->stats().error);
  }
  core_->log_event("logging started: " + file_, now_ns());

  thumb_msg_.pixels().reserve(kMaxThumbnailPixels);
  if (!cameras.empty()) thumb_pub_ = &publish<nao::Thumbnail>(topics::thumbnail);
  status_pub_ = &publish<nao::LoggerStatus>(topics::logger_status);
  if (gate_) subscribe<nao::GameState>(topics::game_state, [this](const nao::GameState& gs) { on_game_state(gs); });

  raw_ = std::make_unique<RawParticipant>(participant().dds(), "logger-raw@" + robot(), robot());
  for (size_t k = 0; k < plain_ids.size(); ++k) {
    auto tap = std::make_unique<TopicTap>(*core_, plain_ids[k]);
    raw_->add_reader(h.topics[plain_ids[k]].name, h.topics[plain_ids[k]].type, reader_profile, *tap);
    taps_.push_back(std::move(tap));
  }
  for (size_t k = 0; k < camera_ids.size(); ++k) {
    auto tap = std::make_unique<CameraTap>(*this, *core_, camera_ids[k], thumb_id, block_x, block_y, full_hz);
    raw_->add_reader(h.topics[camera_ids[k]].name, h.topics[camera_ids[k]].type, reader_profile, *tap);
    taps_.push_back(std::move(tap));
  }
  every(std::chrono::seconds(1), [this] { publish_status(); });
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
