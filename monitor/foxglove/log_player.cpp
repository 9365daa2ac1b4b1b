#include "monitor/foxglove/log_player.hpp"

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "monitor/foxglove/derived.hpp"
#include "services/logger/log_reader.hpp"
#include "tools/log/schema.hpp"

namespace naostack::foxglove {

using Clock = std::chrono::steady_clock;

LogSpan scan_log(const std::string& file, logger::FileHeader* header)
{
  logger::LogReader r(file);
  const auto& h = r.header();
  LogSpan span;
  span.start_ns = UINT64_MAX;
  while (r.next_block()) {
    for (const auto& rec : r.records()) {
      if (rec.header.topic >= h.topics.size()) continue;  // the logger's own records
      const uint64_t t = logtool::log_time_ns(h, rec.header.receive_ns);
      span.start_ns = std::min(span.start_ns, t);
      span.end_ns = std::max(span.end_ns, t);
      span.records++;
    }
  }
  if (!span.records) span.start_ns = span.end_ns = h.start_wall_ns;
  if (header) *header = h;
  return span;
}

struct LogPlayer::Impl {
  Server& server;
  std::string file;
  logger::FileHeader h;
  std::vector<ChannelId> channel;             // per topic of the header
  std::vector<std::vector<ChannelId>> extra;  // its foxglove.* channels
  Derived derived{server};

  std::mutex mu;
  std::condition_variable cv;
  bool stop = false;
  bool playing = false;
  float speed = 1;
  std::optional<uint64_t> seek;
  std::vector<std::string> answers;  // request ids to answer
  bool replan = true;                // play, speed or position changed: new time anchor
  PlayerStats counters;
  std::thread thread;

  // The reading position (player thread only).
  std::unique_ptr<logger::LogReader> reader;
  size_t index = 0;
  uint64_t current_ns = 0;

  Impl(Server& s, std::string f) : server(s), file(std::move(f)) {}

  // The next topic record, or null at the end.
  const logger::Record* peek()
  {
    for (;;) {
      const auto& recs = reader->records();
      while (index < recs.size() && recs[index].header.topic >= h.topics.size()) ++index;
      if (index < recs.size()) return &recs[index];
      if (!reader->next_block()) return nullptr;
      index = 0;
    }
  }

  void reposition(uint64_t t)
  {
    reader = std::make_unique<logger::LogReader>(file);
    index = 0;
    while (const auto* r = peek()) {
      if (logtool::log_time_ns(h, r->header.receive_ns) >= t) break;
      ++index;
    }
    current_ns = t;
  }

  void run()
  {
    reposition(0);
    if (const auto* r = peek()) current_ns = logtool::log_time_ns(h, r->header.receive_ns);
    Clock::time_point wall0;
    uint64_t log0 = 0;
    bool ended = false;
    std::unique_lock lock(mu);
    while (!stop) {
      if (seek || !answers.empty()) {
        const bool did_seek = seek.has_value();
        if (seek) {
          const uint64_t t = *seek;
          seek.reset();
          lock.unlock();
          reposition(t);
          ended = false;
          server.time(current_ns);
          lock.lock();
          counters.seeks++;
          counters.ended = false;
          replan = true;
        }
        const auto status = ended ? PlaybackStatus::ended : playing ? PlaybackStatus::playing : PlaybackStatus::paused;
        for (const auto& id : answers) server.playback_state(status, current_ns, speed, did_seek, id);
        answers.clear();
        continue;
      }
      if (!playing || ended) {
        cv.wait(lock);
        continue;
      }
      lock.unlock();
      const logger::Record* rec = peek();
      lock.lock();
      if (!rec) {
        ended = true;
        playing = false;
        counters.ended = true;
        server.playback_state(PlaybackStatus::ended, current_ns, speed, false, "");
        continue;
      }
      const uint64_t t = logtool::log_time_ns(h, rec->header.receive_ns);
      if (replan) {
        wall0 = Clock::now();
        log0 = std::min(current_ns, t);
        replan = false;
      }
      const auto due = wall0 + std::chrono::nanoseconds(static_cast<int64_t>(static_cast<double>(t - log0) / speed));
      if (Clock::now() < due) {
        cv.wait_until(lock, due);
        continue;  // a request may have come
      }
      lock.unlock();
      const auto topic = rec->header.topic;
      const ChannelId ch = channel[topic];
      const bool convert = derived.wanted(h.robot, h.topics[topic].name, extra[topic]);
      if (server.subscribed(ch) || convert) {
        auto p = std::make_shared<const std::vector<uint8_t>>(rec->cdr, rec->cdr + rec->header.length);
        if (server.subscribed(ch)) server.publish(ch, t, p);
        if (convert) derived.convert(h.robot, h.topics[topic].name, h.topics[topic].type, p, extra[topic], t);
      }
      server.time(t);
      ++index;
      lock.lock();
      current_ns = t;
      counters.sent++;
    }
  }

  void request(const PlaybackRequest& r)
  {
    std::lock_guard lock(mu);
    if (r.play != playing || (r.speed > 0 && r.speed != speed)) replan = true;
    playing = r.play;
    if (r.speed > 0) speed = r.speed;
    if (r.seek_ns) seek = *r.seek_ns;
    answers.push_back(r.request_id);
    cv.notify_all();
  }
};

LogPlayer::LogPlayer(Server& server, const std::string& file) : impl_(std::make_unique<Impl>(server, file))
{
  auto& im = *impl_;
  im.reader = std::make_unique<logger::LogReader>(file);
  im.h = im.reader->header();
  for (const auto& t : im.h.topics) {
    const auto s = logtool::topic_schema(t.type, im.h.idl_text);
    im.channel.push_back(
        server.add_channel({im.h.robot + "/" + t.name, logtool::kMessageEncoding, s.name, s.data, s.encoding}));
    im.extra.push_back(im.derived.add(im.h.robot, t.name));
  }
  server.on_playback([&im](const PlaybackRequest& r) { im.request(r); });
  im.thread = std::thread([&im] { im.run(); });
}

LogPlayer::~LogPlayer()
{
  impl_->server.on_playback(nullptr);
  {
    std::lock_guard lock(impl_->mu);
    impl_->stop = true;
    impl_->cv.notify_all();
  }
  impl_->thread.join();
}

void LogPlayer::play(float speed)
{
  impl_->request({true, speed, std::nullopt, ""});
}

PlayerStats LogPlayer::stats() const
{
  std::lock_guard lock(impl_->mu);
  return impl_->counters;
}

}  // namespace naostack::foxglove
