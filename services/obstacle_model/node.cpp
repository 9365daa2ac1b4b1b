#include "services/obstacle_model/node.hpp"

#include <algorithm>
#include <chrono>

#include "hal_nao/lola_layout.hpp"

namespace naostack::obstacle_model {

const runtime::ParamTable<NodeParams>& node_table()
{
  static const auto t = runtime::ParamTable<NodeParams>()
                            .nested("", &NodeParams::model, params_table())
                            .number("publish_period_ms", &NodeParams::publish_period_ms, runtime::in(1, 10000), "ms",
                                    "nao/obstacle_model this often (12: the LoLA rate, 83 Hz)");
  return t;
}

ObstacleModelNode::ObstacleModelNode(runtime::NodeContext& ctx)
    : Node(ctx), p_(declare(node_table())), model_(p_.model), bumpers_(model_.params()), arms_(model_.params()),
      pub_(publish(topics::obstacle_model))
{
  out_->obstacles().reserve(ObstacleModel::max_tracks);
  batch_.reserve(nao::MAX_OBSTACLES);
  subscribe(topics::us_obstacles, [this](const nao::UsObstacles& m) { on_sonar(m); });
  subscribe(topics::visual_obstacles, [this](const nao::VisualObstacles& m) { on_vision(m); });
  subscribe(topics::sensors, [this](const nao::SensorFrame& m) { on_sensors(m); });
  subscribe(topics::joint_command, [this](const nao::JointCommand& m) { on_command(m); });
  subscribe(topics::odometry, [this](const nao::Odometry& o) {
    model_.odometry({o.pose().x_m(), o.pose().y_m(), o.pose().theta_rad()});
  });
  every(
      std::chrono::milliseconds(p_.publish_period_ms), [this] { tick(); },
      "predict, merge and forget the tracks, publish nao/obstacle_model");
}

void ObstacleModelNode::on_sonar(const nao::UsObstacles& m)
{
  batch_.clear();
  for (const auto& o : m.obstacles()) {
    Eigen::Matrix2d c;
    c << o.covariance().xx(), o.covariance().xy(), o.covariance().xy(), o.covariance().yy();
    batch_.push_back(sonar_measurement({o.center_m().x(), o.center_m().y()}, c, model_.params()));
  }
  model_.add_all(m.header().stamp_ns(), batch_);
}

void ObstacleModelNode::on_vision(const nao::VisualObstacles& m)
{
  batch_.clear();
  for (const auto& o : m.obstacles())
    batch_.push_back(vision_measurement({o.foot_field_m().x(), o.foot_field_m().y()}, model_.params()));
  model_.add_all(m.image_stamp_ns() ? m.image_stamp_ns() : m.header().stamp_ns(), batch_);
}

void ObstacleModelNode::on_sensors(const nao::SensorFrame& m)
{
  using namespace lola;
  const uint64_t t = m.header().stamp_ns();
  std::array<Measurement, 2> ms;
  const auto& touch = m.touch();
  int n = bumpers_.update(touch[LFoot_Bumper_Left], touch[LFoot_Bumper_Right], touch[RFoot_Bumper_Left],
                          touch[RFoot_Bumper_Right], ms);
  for (int i = 0; i < n; ++i) model_.add(t, ms[static_cast<size_t>(i)]);
  n = arms_.update(t, m.position_rad()[LShoulderPitch], m.position_rad()[RShoulderPitch], ms);
  for (int i = 0; i < n; ++i) model_.add(t, ms[static_cast<size_t>(i)]);
}

void ObstacleModelNode::on_command(const nao::JointCommand& m)
{
  using namespace lola;
  arms_.command(m.header().stamp_ns(), m.position_rad()[LShoulderPitch], m.position_rad()[RShoulderPitch],
                m.stiffness()[LShoulderPitch], m.stiffness()[RShoulderPitch]);
}

void ObstacleModelNode::tick()
{
  // Header stamps are the robot clock (CLOCK_MONOTONIC, DESIGN §4), so "now" forgets tracks
  // even when every input has stopped.
  const uint64_t now = std::max(runtime::now_ns(), model_.latest_ns());
  model_.update(now);
  nao::ObstacleModel& out = *out_;
  out.header().stamp_ns(now);
  out.obstacles().clear();
  const Params& p = model_.params();
  for (const Track& t : model_.tracks()) {
    nao::TrackedObstacle o;
    o.id(t.id);
    o.position_m().x(static_cast<float>(t.position().x()));
    o.position_m().y(static_cast<float>(t.position().y()));
    const Eigen::Matrix2d c = t.position_covariance();
    o.covariance().xx(static_cast<float>(c(0, 0)));
    o.covariance().xy(static_cast<float>(c(0, 1)));
    o.covariance().yy(static_cast<float>(c(1, 1)));
    const bool vv = t.velocity_valid(p);
    o.velocity_valid(vv);
    o.velocity_mps().x(vv ? static_cast<float>(t.velocity().x()) : 0.f);
    o.velocity_mps().y(vv ? static_cast<float>(t.velocity().y()) : 0.f);
    o.last_seen_ns(t.last_seen_ns);
    o.sources(t.sources(now, p));
    out.obstacles().push_back(o);
  }
  pub_.publish(out);
}

}  // namespace naostack::obstacle_model
