#include "sim/app/sim_node.hpp"

#include <cmath>
#include <filesystem>
#include <iostream>

namespace naostack::sim {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kGravity = 9.81;

std::filesystem::path scenario_file(const std::string& name, const std::string& config_origin)
{
  // A bare name is config/scenarios/<name>.yaml next to the config file; a path is used as is.
  if (name.find('/') != std::string::npos || (name.size() > 5 && name.substr(name.size() - 5) == ".yaml")) return name;
  const std::filesystem::path cfg = config_origin;
  return cfg.parent_path() / "scenarios" / (name + ".yaml");
}
}  // namespace

const Pose2& DriftingOdometry::update(const Pose2& truth)
{
  if (!started_) {
    reset(truth);
    return odom_;
  }
  // True motion since the last update in the robot frame, distorted by the drift model.
  const Pose2 delta = last_.inverse() * truth;
  last_ = truth;
  const double dist = std::hypot(delta.x, delta.y);
  const Pose2 measured{delta.x * (1 + drift_.scale_x), delta.y * (1 + drift_.scale_y),
                       delta.theta * (1 + drift_.scale_theta) + drift_.theta_per_m * dist};
  odom_ = odom_ * measured;
  return odom_;
}

double scenario_time(const Scenario& s, uint64_t start_ns, uint64_t now, bool loop)
{
  const double t = now > start_ns ? static_cast<double>(now - start_ns) * 1e-9 : 0.0;
  return loop ? std::fmod(t, s.duration_s) : t;
}

WorldLola::WorldLola(const World& world, uint64_t start_ns, bool loop, SonarConfig sonar)
    : world_(world), start_ns_(start_ns), loop_(loop), sonar_(sonar)
{
  state_.obstacles.reserve(world.scenario().robots.size());
}

void WorldLola::update(uint64_t t_ns, const lola_sim::JointState&, lola_sim::SensorValues& out)
{
  world_.at(scenario_time(world_.scenario(), start_ns_, t_ns, loop_), state_);
  // Head and leg joints follow the world: the images are rendered with these angles, so a camera
  // matrix computed from nao/sensors matches the one in the images. Arms stay with the
  // simulator's joint model (they follow the client's commands).
  using namespace geometry;
  for (Joint j : {HeadYaw, HeadPitch, LHipYawPitch, LHipRoll, LHipPitch, LKneePitch, LAnklePitch, LAnkleRoll, RHipRoll,
                  RHipPitch, RKneePitch, RAnklePitch, RAnkleRoll})
    out.position_rad[static_cast<size_t>(j)] = state_.joints[static_cast<size_t>(j)];
  // IMU: torso angles, gravity in the torso frame (LoLA: -g on z when upright), their rates.
  out.angles_rad = {static_cast<float>(state_.torso_angle_x), static_cast<float>(state_.torso_angle_y)};
  const Eigen::Vector3d g = geometry::torso_rotation(state_.torso_angle_x, state_.torso_angle_y).transpose() *
                            Eigen::Vector3d(0, 0, -kGravity);
  out.accelerometer_mps2 = {static_cast<float>(g.x()), static_cast<float>(g.y()), static_cast<float>(g.z())};
  if (last_t_ns_ != 0 && t_ns > last_t_ns_) {
    const double dt = static_cast<double>(t_ns - last_t_ns_) * 1e-9;
    out.gyroscope_radps = {static_cast<float>((state_.torso_angle_x - last_angle_x_) / dt),
                           static_cast<float>((state_.torso_angle_y - last_angle_y_) / dt),
                           static_cast<float>(state_.robot_velocity.theta)};
  }
  last_t_ns_ = t_ns;
  last_angle_x_ = state_.torso_angle_x;
  last_angle_y_ = state_.torso_angle_y;
  // Sonar from the same world as the images.
  const auto d = world_.sonar(state_, frames_++, sonar_);
  out.sonar_m = {d[0], d[1]};
}

SimNode::SimNode(runtime::NodeContext& ctx) : Node(ctx)
{
  const std::string scenario = param<std::string>("scenario");
  loop_ = param<bool>("loop");
  camera_rate_hz_ = param<double>("camera.rate_hz");
  cameras_[0] = param<bool>("camera.upper");
  cameras_[1] = param<bool>("camera.lower");
  publish_truth_ = param<bool>("ground_truth");
  const double odom_rate = param<double>("odometry.rate_hz");
  OdometryDrift drift;
  drift.scale_x = param<double>("odometry.drift_scale_x");
  drift.scale_y = param<double>("odometry.drift_scale_y");
  drift.scale_theta = param<double>("odometry.drift_scale_theta");
  drift.theta_per_m = param<double>("odometry.drift_theta_per_m");
  SonarConfig sonar;
  auto cone = [&](const std::string& side, SonarCone& c) {
    c.x_m = param<double>("sonar." + side + ".x_m");
    c.y_m = param<double>("sonar." + side + ".y_m");
    c.heading_rad = param<double>("sonar." + side + ".heading_deg") * kPi / 180;
    c.opening_rad = param<double>("sonar." + side + ".opening_deg") * kPi / 180;
  };
  cone("left", sonar.left);
  cone("right", sonar.right);
  sonar.min_m = param<double>("sonar.min_m");
  sonar.max_m = param<double>("sonar.max_m");
  sonar.noise_sigma_m = param<double>("sonar.noise_sigma_m");
  const bool lola_enabled = param<bool>("lola.enabled");
  const std::string lola_socket = param<std::string>("lola.socket");
  const int lola_priority = param<int>("lola.realtime_priority");
  if (camera_rate_hz_ <= 0 || camera_rate_hz_ > 120)
    throw runtime::ParamError(params().origin(), "camera.rate_hz", "must be in (0, 120]");
  if (odom_rate <= 0 || odom_rate > 1000)
    throw runtime::ParamError(params().origin(), "odometry.rate_hz", "must be in (0, 1000]");
  if (lola_priority < 0 || lola_priority > 99)
    throw runtime::ParamError(params().origin(), "lola.realtime_priority", "must be 0..99 (0: normal scheduling)");

  try {
    world_ = std::make_unique<World>(load_scenario(scenario_file(scenario, params().origin())));
  } catch (const ScenarioError& e) {
    throw runtime::ParamError(params().origin(), "scenario", e.what());
  }
  for (int cam = 0; cam < 2; ++cam) {
    if (!cameras_[cam]) continue;
    auto p = std::make_unique<CameraPipe>();
    p->cam = cam;
    p->renderer = std::make_unique<Renderer>(*world_);
    p->image = std::make_unique<nao::CameraImage>();
    p->truth_msg = std::make_unique<nao::GroundTruth>();
    p->truth_msg->obstacles().reserve(32);
    p->truth_msg->boundary_row().reserve(640);
    p->state.obstacles.reserve(world_->scenario().robots.size());
    pipes_.push_back(std::move(p));
  }
  odom_state_.obstacles.reserve(world_->scenario().robots.size());
  odometry_ = std::make_unique<DriftingOdometry>(drift);

  if (cameras_[0]) pub_image_[0] = &publish<nao::CameraImage>(topics::camera_upper);
  if (cameras_[1]) pub_image_[1] = &publish<nao::CameraImage>(topics::camera_lower);
  if (publish_truth_) pub_truth_ = &publish<nao::GroundTruth>(topics::ground_truth);
  pub_odom_ = &publish<nao::Odometry>(topics::odometry);
  pub_camera_status_ = &publish<nao::CameraStatus>(topics::camera_status);

  start_ns_ = runtime::now_ns();
  if (lola_enabled) {
    lola_world_ = std::make_unique<WorldLola>(*world_, start_ns_, loop_, sonar);
    lola_sim::LolaSimOptions opt;
    opt.socket_path = lola_socket;
    opt.seed = static_cast<uint32_t>(world_->scenario().seed);
    opt.realtime_priority = lola_priority;
    lola_ = std::make_unique<lola_sim::LolaSimulator>(opt, lola_world_.get());
    lola_->start();
  }
  cycle_truth_ = std::make_unique<nao::GroundTruth>();
  cycle_truth_->obstacles().reserve(32);
  every(std::chrono::nanoseconds(static_cast<int64_t>(1e9 / odom_rate)), [this] { publish_odometry(); });
  for (auto& p : pipes_) p->thread = std::thread([this, raw = p.get()] { camera_loop(*raw); });
  every(std::chrono::seconds(1), [this] { publish_camera_status(); });
}

void SimNode::publish_camera_status()
{
  // The simulated cameras as the camera node reports real ones (nao/camera_status), so health
  // and the monitor show the same on the simulator as on the robot.
  const uint64_t now = runtime::now_ns();
  const double elapsed_s = camera_status_ns_ ? static_cast<double>(now - camera_status_ns_) * 1e-9 : 1.0;
  camera_status_ns_ = now;
  auto& cams = camera_status_.cameras();
  cams.clear();
  for (int cam = 0; cam < 2; ++cam) {
    nao::CameraState st;
    st.camera(static_cast<uint8_t>(cam));
    st.enabled(cameras_[cam]);
    st.device(cam == 0 ? "sim-upper" : "sim-lower");
    for (auto& p : pipes_) {
      if (p->cam != cam) continue;
      st.streaming(!stop_);
      st.frames(p->frames);
      st.dropped(p->dropped);
      st.rate_hz(static_cast<float>(static_cast<double>(st.frames() - p->frames_at_last_status) / elapsed_s));
      p->frames_at_last_status = st.frames();
    }
    cams.push_back(st);
  }
  pub_camera_status_->publish(camera_status_);
}

SimNode::~SimNode()
{
  on_shutdown();
}

void SimNode::on_shutdown()
{
  stop_ = true;
  for (auto& p : pipes_)
    if (p->thread.joinable()) p->thread.join();
  if (lola_) lola_->stop();
}

void SimNode::publish_odometry()
{
  const uint64_t now = runtime::now_ns();
  world_->at(scenario_time(world_->scenario(), start_ns_, now, loop_), odom_state_);
  const Pose2& p = odometry_->update(odom_state_.robot);
  odom_msg_.header().stamp_ns(now);
  odom_msg_.pose().x_m(static_cast<float>(p.x));
  odom_msg_.pose().y_m(static_cast<float>(p.y));
  odom_msg_.pose().theta_rad(static_cast<float>(p.theta));
  odom_msg_.velocity().x_m(static_cast<float>(odom_state_.robot_velocity.x));
  odom_msg_.velocity().y_m(static_cast<float>(odom_state_.robot_velocity.y));
  odom_msg_.velocity().theta_rad(static_cast<float>(odom_state_.robot_velocity.theta));
  pub_odom_->publish(odom_msg_);
  if (!pub_truth_) return;
  // Ground truth of the odometry cycle (camera 255, no image fields): where the robot and the
  // obstacles really are, for evaluating odometry and sonar-based obstacles.
  nao::GroundTruth& g = *cycle_truth_;
  g.header().stamp_ns(now);
  g.image_stamp_ns(0);
  g.camera(255);
  g.robot_pose_field().x_m(static_cast<float>(odom_state_.robot.x));
  g.robot_pose_field().y_m(static_cast<float>(odom_state_.robot.y));
  g.robot_pose_field().theta_rad(static_cast<float>(odom_state_.robot.theta));
  g.ball_field_m().x(static_cast<float>(odom_state_.ball.x()));
  g.ball_field_m().y(static_cast<float>(odom_state_.ball.y()));
  g.obstacles().resize(std::min<size_t>(odom_state_.obstacles.size(), 32));
  for (size_t k = 0; k < g.obstacles().size(); ++k) {
    const ObstacleState& o = odom_state_.obstacles[k];
    const Eigen::Vector2d rel = odom_state_.robot.to_robot({o.pose.x, o.pose.y});
    nao::GroundTruthObstacle& m = g.obstacles()[k];
    m.id(o.id);
    m.position_field_m().x(static_cast<float>(o.pose.x));
    m.position_field_m().y(static_cast<float>(o.pose.y));
    m.position_robot_m().x(static_cast<float>(rel.x()));
    m.position_robot_m().y(static_cast<float>(rel.y()));
    m.in_image(false);
  }
  g.boundary_row().clear();
  std::lock_guard lock(truth_mu_);
  pub_truth_->publish(g);
}

void SimNode::camera_loop(CameraPipe& p)
{
  // Absolute deadlines at the camera rate; the lower camera half a period after the upper, so
  // the load is spread when both share a core. Overloaded: a frame less than a period late is
  // rendered at once, the next on its deadline again; whole periods behind are skipped and
  // counted as dropped, as a camera driver loses the frames nobody took (never a burst).
  const auto period = std::chrono::nanoseconds(static_cast<int64_t>(1e9 / camera_rate_hz_));
  auto next = std::chrono::steady_clock::now() + (p.cam == 1 ? period / 2 : std::chrono::nanoseconds(0));
  const auto id = p.cam == 0 ? geometry::CameraId::Upper : geometry::CameraId::Lower;
  uint64_t frame = 0;  // rendered frames (the noise seed)
  uint64_t slot = 0;   // camera periods since the start: a driver's sequence number
  while (!stop_) {
    while (!stop_ && std::chrono::steady_clock::now() < next)
      std::this_thread::sleep_until(std::min(next, std::chrono::steady_clock::now() + std::chrono::milliseconds(50)));
    if (stop_) break;
    const uint64_t stamp = runtime::now_ns();
    world_->at(scenario_time(world_->scenario(), start_ns_, stamp, loop_), p.state);
    const geometry::CameraMatrix cm = world_->camera_matrix(p.state, id);
    nao::CameraImage& img = *p.image;
    img.header().stamp_ns(stamp);
    img.driver_sequence(slot);
    img.camera(static_cast<uint32_t>(p.cam));
    img.width(static_cast<uint32_t>(p.renderer->width()));
    img.height(static_cast<uint32_t>(p.renderer->height()));
    geometry::to_msg(cm, img.camera_matrix());
    p.renderer->render(p.state, cm, frame++ * 2 + static_cast<uint64_t>(p.cam), img.data().data());
    pub_image_[p.cam]->publish(img);
    if (pub_truth_) {
      p.renderer->ground_truth(p.state, cm, p.truth);
      nao::GroundTruth& g = *p.truth_msg;
      const GroundTruthFrame& t = p.truth;
      g.header().stamp_ns(stamp);
      g.image_stamp_ns(stamp);
      g.camera(static_cast<uint8_t>(p.cam));
      g.robot_pose_field().x_m(static_cast<float>(t.robot.x));
      g.robot_pose_field().y_m(static_cast<float>(t.robot.y));
      g.robot_pose_field().theta_rad(static_cast<float>(t.robot.theta));
      g.ball_field_m().x(static_cast<float>(t.ball.x()));
      g.ball_field_m().y(static_cast<float>(t.ball.y()));
      g.obstacles().resize(std::min<size_t>(t.obstacles.size(), 32));
      for (size_t i = 0; i < g.obstacles().size(); ++i) {
        const ObstacleTruth& o = t.obstacles[i];
        nao::GroundTruthObstacle& m = g.obstacles()[i];
        m.id(o.id);
        m.position_field_m().x(static_cast<float>(o.position_field.x()));
        m.position_field_m().y(static_cast<float>(o.position_field.y()));
        m.position_robot_m().x(static_cast<float>(o.position_robot.x()));
        m.position_robot_m().y(static_cast<float>(o.position_robot.y()));
        m.in_image(o.in_image);
        m.foot_image().x(static_cast<float>(o.foot_image.x()));
        m.foot_image().y(static_cast<float>(o.foot_image.y()));
        for (size_t k = 0; k < 4; ++k) m.bbox_px()[k] = o.bbox_px[k];
        m.visible_height_px(o.visible_height_px);
      }
      g.boundary_row().assign(t.boundary_row.begin(), t.boundary_row.end());
      std::lock_guard lock(truth_mu_);
      pub_truth_->publish(g);
    }
    ++p.frames;
    next += period;
    ++slot;
    // Behind by whole periods: those frames are lost, as a driver loses the frames nobody takes
    // (counted, and their sequence numbers skipped); less than a period late: render at once.
    const auto now = std::chrono::steady_clock::now();
    if (next < now) {
      const auto behind = static_cast<uint64_t>((now - next) / period);
      p.dropped += behind;
      slot += behind;
      next += behind * period;
    }
  }
}

}  // namespace naostack::sim
