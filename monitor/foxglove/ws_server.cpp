#include "monitor/foxglove/ws_server.hpp"

#include <cstring>
#include <iterator>
#include <list>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <unordered_map>
#include <utility>  // before Boost 1.74 asio: its awaitable.hpp uses std::exchange without it

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <nlohmann/json.hpp>

namespace naostack::foxglove {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;
using nlohmann::json;

namespace {

constexpr uint8_t kOpMessageData = 1;
constexpr uint8_t kOpTime = 2;
constexpr uint8_t kOpPlaybackState = 5;
constexpr uint8_t kClientOpPlaybackControl = 3;

template <class T> void put_le(uint8_t* p, T v)
{
  for (size_t i = 0; i < sizeof(T); ++i) p[i] = static_cast<uint8_t>(static_cast<uint64_t>(v) >> (8 * i));
}
template <class T> T get_le(const uint8_t* p)
{
  uint64_t v = 0;
  for (size_t i = 0; i < sizeof(T); ++i) v |= static_cast<uint64_t>(p[i]) << (8 * i);
  return static_cast<T>(v);
}

json timestamp_json(uint64_t ns)
{
  return {{"sec", static_cast<uint32_t>(ns / 1000000000ull)}, {"nsec", static_cast<uint32_t>(ns % 1000000000ull)}};
}

json channel_json(ChannelId id, const Channel& c)
{
  return {{"id", id},
          {"topic", c.topic},
          {"encoding", c.encoding},
          {"schemaName", c.schema_name},
          {"schema", c.schema},
          {"schemaEncoding", c.schema_encoding}};
}

}  // namespace

std::optional<PlaybackRequest> parse_playback_request(const uint8_t* d, size_t n)
{
  // command (1) speed f32 (4) had_seek (1) seek_time u64 (8) request_id length u32 (4) + id
  if (n < 18) return std::nullopt;
  PlaybackRequest r;
  if (d[0] > 1) return std::nullopt;
  r.play = d[0] == 0;
  const uint32_t speed_bits = get_le<uint32_t>(d + 1);
  std::memcpy(&r.speed, &speed_bits, 4);
  if (d[5]) r.seek_ns = get_le<uint64_t>(d + 6);
  const uint32_t len = get_le<uint32_t>(d + 14);
  if (len > n - 18) return std::nullopt;
  r.request_id.assign(reinterpret_cast<const char*>(d + 18), len);
  return r;
}

// What a client is sent, in order: a text message (JSON) or a binary one (a 13-byte message data
// header and the shared sample, or a small binary message in `text`).
struct Out {
  bool binary = false;
  std::string bytes;        // JSON text, or a whole small binary message
  int64_t channel = -1;     // message data: its channel
  uint8_t header[13] = {};  // message data: opcode, subscription id, timestamp
  Payload payload;          // message data: the sample
  size_t size() const { return bytes.size() + (payload ? payload->size() + sizeof(header) : 0); }
};

struct Session;
using SessionPtr = std::shared_ptr<Session>;

struct Session : std::enable_shared_from_this<Session> {
  explicit Session(tcp::socket s) : ws(std::move(s)) {}
  websocket::stream<beast::tcp_stream> ws;
  beast::flat_buffer read_buf;
  http::request<http::string_body> request;
  bool open = false;  // handshake done, not closed
  // Guarded by Impl::mu.
  std::map<uint32_t, ChannelId> subscriptions;  // subscription id -> channel
  std::map<ChannelId, uint32_t> by_channel;     // channel -> subscription id
  std::list<Out> queue;
  std::unordered_map<ChannelId, std::list<Out>::iterator> queued_of_channel;  // newest queued frame
  size_t queued_frames = 0, queued_bytes = 0;
  bool latest_only = false;
  bool writing = false;
  Out in_flight;
};

struct Server::Impl {
  ServerOptions opt;
  net::io_context ioc{1};
  tcp::acceptor acceptor{ioc};
  std::thread thread;

  mutable std::mutex mu;
  std::map<ChannelId, Channel> channels;
  std::map<ChannelId, int> subscribers;
  ChannelId next_channel = 1;
  std::set<SessionPtr> sessions;
  ServerStats counters;
  std::function<void(ChannelId, bool)> subscribed_fn;
  std::function<void(const PlaybackRequest&)> playback_fn;

  void accept()
  {
    acceptor.async_accept(net::make_strand(ioc), [this](beast::error_code ec, tcp::socket s) {
      if (ec) return;  // closed
      s.set_option(tcp::no_delay(true), ec);
      auto session = std::make_shared<Session>(std::move(s));
      handshake(session);
      accept();
    });
  }

  void handshake(const SessionPtr& s)
  {
    beast::get_lowest_layer(s->ws).expires_after(std::chrono::seconds(10));
    http::async_read(s->ws.next_layer(), s->read_buf, s->request, [this, s](beast::error_code ec, size_t) {
      if (ec) return;
      const std::string protocols(s->request[http::field::sec_websocket_protocol]);
      if (!websocket::is_upgrade(s->request) || protocols.find(kSubprotocol) == std::string::npos) {
        // The protocol requires the subprotocol: refuse anything else with a clear answer.
        auto res = std::make_shared<http::response<http::string_body>>(http::status::bad_request, 11);
        res->set(http::field::content_type, "text/plain");
        res->body() =
            std::string("naostack foxglove bridge: a WebSocket with subprotocol ") + kSubprotocol + " is expected\n";
        res->prepare_payload();
        http::async_write(s->ws.next_layer(), *res, [s, res](beast::error_code, size_t) {
          beast::error_code ignored;
          beast::get_lowest_layer(s->ws).socket().shutdown(tcp::socket::shutdown_both, ignored);
        });
        return;
      }
      s->ws.set_option(websocket::stream_base::decorator([](websocket::response_type& res) {
        res.set(http::field::sec_websocket_protocol, kSubprotocol);
        res.set(http::field::server, "naostack-foxglove");
      }));
      s->ws.auto_fragment(false);
      s->ws.read_message_max(1 << 20);
      s->ws.async_accept(s->request, [this, s](beast::error_code ec) {
        if (ec) return;
        beast::get_lowest_layer(s->ws).expires_never();
        s->read_buf.clear();
        opened(s);
        read(s);
      });
    });
  }

  json server_info() const
  {
    json caps = json::array();
    if (opt.time) caps.push_back("time");
    if (opt.ranged_playback) caps.push_back("rangedPlayback");
    json info = {{"op", "serverInfo"},         {"name", opt.name},
                 {"capabilities", caps},       {"supportedEncodings", json::array()},
                 {"metadata", json::object()}, {"sessionId", std::to_string(reinterpret_cast<uintptr_t>(this))}};
    if (opt.ranged_playback) {
      info["dataStartTime"] = timestamp_json(opt.data_start_ns);
      info["dataEndTime"] = timestamp_json(opt.data_end_ns);
    }
    return info;
  }

  void opened(const SessionPtr& s)
  {
    std::lock_guard lock(mu);
    s->open = true;
    sessions.insert(s);
    counters.clients = sessions.size();
    enqueue_text(s, server_info().dump());
    json adv = {{"op", "advertise"}, {"channels", json::array()}};
    for (const auto& [id, c] : channels) adv["channels"].push_back(channel_json(id, c));
    if (!channels.empty()) enqueue_text(s, adv.dump());
  }

  // mu held.
  void enqueue_text(const SessionPtr& s, std::string text, bool binary = false)
  {
    Out o;
    o.binary = binary;
    o.bytes = std::move(text);
    s->queued_bytes += o.size();
    s->queue.push_back(std::move(o));
    kick(s);
  }

  // mu held: starts a write on the I/O thread if none is in flight.
  void kick(const SessionPtr& s)
  {
    if (s->writing || !s->open) return;
    s->writing = true;
    net::post(s->ws.get_executor(), [this, s] { write_next(s); });
  }

  void write_next(const SessionPtr& s)
  {
    {
      std::lock_guard lock(mu);
      if (s->queue.empty() || !s->open) {
        s->writing = false;
        return;
      }
      auto it = s->queue.begin();
      if (it->payload) {
        auto q = s->queued_of_channel.find(static_cast<ChannelId>(it->channel));
        if (q != s->queued_of_channel.end() && q->second == it) s->queued_of_channel.erase(q);
        s->queued_frames--;
      }
      s->queued_bytes -= it->size();
      s->in_flight = std::move(*it);
      s->queue.pop_front();
      if (s->queue.empty() && s->latest_only) {
        s->latest_only = false;
        counters.latest_only_now--;
      }
    }
    s->ws.binary(s->in_flight.binary || s->in_flight.payload);
    auto done = [this, s](beast::error_code ec, size_t) {
      if (ec) {
        close(s);
        return;
      }
      {
        std::lock_guard lock(mu);
        if (s->in_flight.payload) counters.frames_sent++;
        s->in_flight = Out();
      }
      write_next(s);
    };
    if (s->in_flight.payload) {
      const std::array<net::const_buffer, 2> bufs{net::buffer(s->in_flight.header, sizeof(s->in_flight.header)),
                                                  net::buffer(*s->in_flight.payload)};
      s->ws.async_write(bufs, done);
    } else {
      s->ws.async_write(net::buffer(s->in_flight.bytes), done);
    }
  }

  void read(const SessionPtr& s)
  {
    s->ws.async_read(s->read_buf, [this, s](beast::error_code ec, size_t) {
      if (ec) {
        close(s);
        return;
      }
      const auto data = s->read_buf.data();
      const auto* bytes = static_cast<const uint8_t*>(data.data());
      if (s->ws.got_text()) {
        handle_text(s, std::string(reinterpret_cast<const char*>(bytes), data.size()));
      } else {
        handle_binary(s, bytes, data.size());
      }
      s->read_buf.consume(s->read_buf.size());
      read(s);
    });
  }

  void warn(const SessionPtr& s, const std::string& message)
  {
    std::lock_guard lock(mu);
    enqueue_text(s, json{{"op", "status"}, {"level", 1}, {"message", message}}.dump());
  }

  void handle_text(const SessionPtr& s, const std::string& text)
  {
    json m = json::parse(text, nullptr, false);
    if (m.is_discarded() || !m.is_object() || !m.contains("op") || !m["op"].is_string()) {
      warn(s, "naostack: a client message that is not a JSON object with an \"op\" was ignored");
      return;
    }
    const std::string op = m["op"];
    std::vector<std::pair<ChannelId, bool>> changed;
    if (op == "subscribe" && m.contains("subscriptions") && m["subscriptions"].is_array()) {
      std::lock_guard lock(mu);
      for (const auto& sub : m["subscriptions"]) {
        if (!sub.is_object() || !sub.contains("id") || !sub.contains("channelId") || !sub["id"].is_number_unsigned() ||
            !sub["channelId"].is_number_unsigned())
          continue;
        const uint32_t sid = sub["id"];
        const ChannelId ch = sub["channelId"];
        if (!channels.count(ch) || s->subscriptions.count(sid) || s->by_channel.count(ch)) continue;
        s->subscriptions[sid] = ch;
        s->by_channel[ch] = sid;
        if (subscribers[ch]++ == 0) changed.emplace_back(ch, true);
      }
    } else if (op == "unsubscribe" && m.contains("subscriptionIds") && m["subscriptionIds"].is_array()) {
      std::lock_guard lock(mu);
      for (const auto& id : m["subscriptionIds"]) {
        if (!id.is_number_unsigned()) continue;
        auto it = s->subscriptions.find(id.get<uint32_t>());
        if (it == s->subscriptions.end()) continue;
        s->by_channel.erase(it->second);
        if (--subscribers[it->second] == 0) changed.emplace_back(it->second, false);
        s->subscriptions.erase(it);
      }
    } else {
      warn(s, "naostack: client operation '" + op + "' is not supported by this server");
    }
    if (subscribed_fn) {
      for (const auto& [ch, on] : changed) subscribed_fn(ch, on);
    }
  }

  void handle_binary(const SessionPtr& s, const uint8_t* d, size_t n)
  {
    if (n >= 1 && d[0] == kClientOpPlaybackControl && opt.ranged_playback) {
      const auto r = parse_playback_request(d + 1, n - 1);
      if (!r) {
        warn(s, "naostack: malformed playback control request ignored");
        return;
      }
      if (playback_fn) playback_fn(*r);
      return;
    }
    warn(s, "naostack: binary client message with opcode " + std::to_string(n ? d[0] : 0) + " is not supported");
  }

  void close(const SessionPtr& s)
  {
    std::vector<ChannelId> gone;
    {
      std::lock_guard lock(mu);
      if (!sessions.erase(s)) return;
      s->open = false;
      for (const auto& [sid, ch] : s->subscriptions) {
        auto it = subscribers.find(ch);
        if (it != subscribers.end() && --it->second == 0) gone.push_back(ch);
      }
      s->subscriptions.clear();
      s->by_channel.clear();
      if (s->latest_only) counters.latest_only_now--;
      s->queue.clear();
      s->queued_of_channel.clear();
      counters.clients = sessions.size();
    }
    beast::error_code ignored;
    beast::get_lowest_layer(s->ws).socket().close(ignored);
    if (subscribed_fn) {
      for (auto ch : gone) subscribed_fn(ch, false);
    }
  }

  // mu held.
  void broadcast(const std::string& text, bool binary = false)
  {
    for (const auto& s : sessions) enqueue_text(s, text, binary);
  }
};

Server::Server(const ServerOptions& options) : impl_(std::make_unique<Impl>())
{
  impl_->opt = options;
  auto& a = impl_->acceptor;
  beast::error_code ec;
  const auto address = net::ip::make_address(options.address, ec);
  if (ec) throw std::runtime_error("foxglove bridge: '" + options.address + "' is not an IP address");
  const tcp::endpoint ep(address, options.port);
  a.open(ep.protocol(), ec);
  if (!ec) a.set_option(net::socket_base::reuse_address(true), ec);
  if (!ec) a.bind(ep, ec);
  if (!ec) a.listen(net::socket_base::max_listen_connections, ec);
  if (ec) {
    throw std::runtime_error("foxglove bridge: cannot listen on " + options.address + ":" +
                             std::to_string(options.port) + ": " + ec.message());
  }
  impl_->accept();
  impl_->thread = std::thread([this] { impl_->ioc.run(); });
}

Server::~Server()
{
  net::post(impl_->ioc, [this] {
    beast::error_code ignored;
    impl_->acceptor.close(ignored);
    std::set<SessionPtr> all;
    {
      std::lock_guard lock(impl_->mu);
      all = impl_->sessions;
    }
    for (const auto& s : all) impl_->close(s);
    impl_->ioc.stop();
  });
  impl_->thread.join();
}

uint16_t Server::port() const
{
  return impl_->acceptor.local_endpoint().port();
}

void Server::on_subscribed(std::function<void(ChannelId, bool)> fn)
{
  std::lock_guard lock(impl_->mu);
  impl_->subscribed_fn = std::move(fn);
}

void Server::on_playback(std::function<void(const PlaybackRequest&)> fn)
{
  std::lock_guard lock(impl_->mu);
  impl_->playback_fn = std::move(fn);
}

ChannelId Server::add_channel(const Channel& c)
{
  std::lock_guard lock(impl_->mu);
  const ChannelId id = impl_->next_channel++;
  impl_->channels[id] = c;
  impl_->broadcast(json{{"op", "advertise"}, {"channels", json::array({channel_json(id, c)})}}.dump());
  return id;
}

void Server::remove_channel(ChannelId id)
{
  std::lock_guard lock(impl_->mu);
  if (!impl_->channels.erase(id)) return;
  impl_->subscribers.erase(id);
  for (const auto& s : impl_->sessions) {
    auto it = s->by_channel.find(id);
    if (it == s->by_channel.end()) continue;
    s->subscriptions.erase(it->second);
    s->by_channel.erase(it);
  }
  impl_->broadcast(json{{"op", "unadvertise"}, {"channelIds", json::array({id})}}.dump());
}

bool Server::subscribed(ChannelId id) const
{
  std::lock_guard lock(impl_->mu);
  auto it = impl_->subscribers.find(id);
  return it != impl_->subscribers.end() && it->second > 0;
}

void Server::publish(ChannelId id, uint64_t timestamp_ns, Payload payload)
{
  auto& im = *impl_;
  std::lock_guard lock(im.mu);
  for (const auto& s : im.sessions) {
    auto sub = s->by_channel.find(id);
    if (sub == s->by_channel.end()) continue;
    im.counters.frames_queued++;
    const size_t bytes = payload->size() + 13;
    if (!s->latest_only &&
        (s->queued_frames >= im.opt.max_queued_frames || s->queued_bytes + bytes > im.opt.max_queued_bytes)) {
      s->latest_only = true;
      im.counters.latest_only_now++;
    }
    if (s->latest_only) {
      auto q = s->queued_of_channel.find(id);
      if (q != s->queued_of_channel.end()) {
        // Latest only: the newer sample takes the queued one's place.
        Out& o = *q->second;
        s->queued_bytes -= o.size();
        o.payload = payload;
        put_le<uint64_t>(o.header + 5, timestamp_ns);
        s->queued_bytes += o.size();
        im.counters.frames_dropped++;
        continue;
      }
    }
    Out o;
    o.channel = id;
    o.header[0] = kOpMessageData;
    put_le<uint32_t>(o.header + 1, sub->second);
    put_le<uint64_t>(o.header + 5, timestamp_ns);
    o.payload = payload;
    s->queued_bytes += o.size();
    s->queued_frames++;
    s->queue.push_back(std::move(o));
    s->queued_of_channel[id] = std::prev(s->queue.end());
    im.kick(s);
  }
}

void Server::time(uint64_t timestamp_ns)
{
  std::string m(9, '\0');
  m[0] = static_cast<char>(kOpTime);
  put_le<uint64_t>(reinterpret_cast<uint8_t*>(m.data()) + 1, timestamp_ns);
  std::lock_guard lock(impl_->mu);
  impl_->broadcast(m, true);
}

void Server::playback_state(PlaybackStatus status, uint64_t current_ns, float speed, bool did_seek,
                            const std::string& request_id)
{
  std::string m(1 + 1 + 8 + 4 + 1 + 4 + request_id.size(), '\0');
  auto* p = reinterpret_cast<uint8_t*>(m.data());
  p[0] = kOpPlaybackState;
  p[1] = static_cast<uint8_t>(status);
  put_le<uint64_t>(p + 2, current_ns);
  uint32_t speed_bits;
  std::memcpy(&speed_bits, &speed, 4);
  put_le<uint32_t>(p + 10, speed_bits);
  p[14] = did_seek ? 1 : 0;
  put_le<uint32_t>(p + 15, static_cast<uint32_t>(request_id.size()));
  std::memcpy(p + 19, request_id.data(), request_id.size());
  std::lock_guard lock(impl_->mu);
  impl_->broadcast(m, true);
}

void Server::status(int level, const std::string& message)
{
  std::lock_guard lock(impl_->mu);
  impl_->broadcast(json{{"op", "status"}, {"level", level}, {"message", message}}.dump());
}

ServerStats Server::stats() const
{
  std::lock_guard lock(impl_->mu);
  return impl_->counters;
}

}  // namespace naostack::foxglove
