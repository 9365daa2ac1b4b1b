// identity node (issue 18): publishes the robot's one identity on nao/identity (latched: a node
// that starts later gets it at once) and applies run-time changes from the team laptop
// (team/identity_request, `naostack replace`): a request for this robot that passes
// identity::check() becomes the new identity, is kept in kept_file when one is configured, and
// is published with revision + 1 and the request as its source. A refused request is said on
// stderr, naming the request and the reason; the identity stays.
#pragma once

#include "services/identity/identity.hpp"
#include "services/runtime/node.hpp"

namespace naostack::identity {

class IdentityNode : public runtime::Node {
public:
  explicit IdentityNode(runtime::NodeContext& ctx);
  ~IdentityNode() override;

private:
  void on_request(const nao::IdentityRequest& r);
  void publish_identity();

  Params p_;
  Identity id_;
  std::string source_;
  uint32_t revision_ = 0;
  uint32_t last_request_ = 0;
  std::string last_requester_;
  runtime::Publication<nao::Identity>& pub_;
};

}  // namespace naostack::identity
