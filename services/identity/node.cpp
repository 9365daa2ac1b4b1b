#include "services/identity/node.hpp"

namespace naostack::identity {

IdentityNode::IdentityNode(runtime::NodeContext& ctx)
    : Node(ctx), p_(declare(params_table())), id_(p_.identity()), source_("config"), pub_(publish(topics::identity))
{
  if (!p_.kept_file.empty() && !describing()) {
    std::string error;
    if (auto kept = load_kept(p_.kept_file, error)) {
      diag(runtime::Severity::info, "kept",
           "kept from " + p_.kept_file + ": " + describe(*kept) + " (configured: " + describe(id_) + ")");
      id_ = *kept;
      source_ = "kept";
    } else if (!error.empty()) {
      diag(runtime::Severity::error, "kept", error + "; the configured " + describe(id_) + " holds");
    }
  }
  // Every robot's requests arrive in the laptop's partition: the robot name in it says for whom.
  subscribe(
      topics::identity_request, [this](const nao::IdentityRequest& r) { on_request(r); }, "", "*");
  if (describing()) return;
  std::lock_guard lock(mutex());
  publish_identity();
  diag(runtime::Severity::info, "identity", robot() + ": " + describe(id_) + " (" + source_ + ")");
}

IdentityNode::~IdentityNode()
{
  shutdown();
}

void IdentityNode::on_request(const nao::IdentityRequest& r)
{
  if (r.robot_name().to_string() != robot()) return;
  // Latched: a reconnecting laptop's last request arrives again; apply each one once.
  if (r.request_id() == last_request_ && r.requested_by().to_string() == last_requester_) return;
  last_request_ = r.request_id();
  last_requester_ = r.requested_by().to_string();
  const Identity want{r.team_number(), r.player_number(), r.goalkeeper()};
  const std::string from = "request " + std::to_string(r.request_id()) + " from " + r.requested_by().to_string();
  if (const std::string why = check(want); !why.empty()) {
    diag(runtime::Severity::error, "request", from + " refused: " + why + "; " + describe(id_) + " holds");
    return;
  }
  if (!p_.kept_file.empty()) {
    try {
      save_kept(p_.kept_file, want, from);
    } catch (const std::exception& e) {
      // Applied all the same: the game needs the number now; a restart returns to the old one.
      diag(runtime::Severity::error, "keep", std::string(e.what()) + ": applied, but not kept across a restart");
    }
  }
  diag(runtime::Severity::info, "identity", from + ": " + describe(id_) + " -> " + describe(want));
  id_ = want;
  source_ = from;
  publish_identity();
}

void IdentityNode::publish_identity()
{
  nao::Identity m;
  m.robot_name(robot().substr(0, 32));
  m.team_number(static_cast<uint8_t>(id_.team_number));
  m.player_number(static_cast<uint8_t>(id_.player_number));
  m.goalkeeper(id_.goalkeeper);
  m.revision(++revision_);
  m.source(source_.substr(0, 64));
  pub_.publish(m);
}

}  // namespace naostack::identity
