#include "sim/app/sim_node.hpp"

#include <cmath>
#include <filesystem>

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

void WorldLola::update(uint64_t t_ns, const lola_sim::JointState& joints, lola_sim::SensorValues& out)
{
  world_.at(scenario_time(world_.scenario(), start_ns_, t_ns, loop_), state_);
  // The arms are where the simulator's joint model has them (they follow the client's commands):
  // the sonar hears them there.
  using geometry::Joint;
  for (Joint j : {Joint::LShoulderPitch, Joint::LShoulderRoll, Joint::LElbowYaw, Joint::LElbowRoll,
                  Joint::RShoulderPitch, Joint::RShoulderRoll, Joint::RElbowYaw, Joint::RElbowRoll})
    state_.joints[static_cast<size_t>(j)] = joints.position_rad[static_cast<size_t>(j)];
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
  // Sonar from the same world as the images: one measurement every update_frames frames, which
  // LoLA repeats until the next.
  if (frames_ % static_cast<uint64_t>(sonar_.update_frames) == 0) sonar_m_ = world_.sonar(state_, frames_, sonar_);
  ++frames_;
  out.sonar_m = sonar_m_;
}

const runtime::ParamTable<SimParams>& node_table()
{
  using runtime::in;
  using runtime::Limits;
  static const auto t =
      runtime::ParamTable<SimParams>()
          .text("scenario", &SimParams::scenario, {}, "config/scenarios/<name>.yaml, or a path to a scenario file",
                true)
          .flag("loop", &SimParams::loop, "restart the scenario after its duration_s")
          .flag("ground_truth", &SimParams::ground_truth, "publish sim/ground_truth per image and odometry cycle")
          .number("camera.rate_hz", &SimParams::camera_rate_hz, Limits{0, 120, true, false}, "Hz",
                  "per camera (DESIGN §6: NAO V6 cameras run 30 Hz)")
          .flag(
              "camera.upper", [](SimParams& p) -> bool& { return p.camera[0]; }, "publish nao/camera/upper")
          .flag(
              "camera.lower", [](SimParams& p) -> bool& { return p.camera[1]; }, "publish nao/camera/lower")
          .number("odometry.rate_hz", &SimParams::odometry_rate_hz, Limits{0, 1000, true, false}, "Hz",
                  "nao/odometry rate (DESIGN §6: one per 12 ms LoLA cycle)")
          .number(
              "odometry.drift_scale_x", [](SimParams& p) -> double& { return p.drift.scale_x; }, in(-1, 1), "",
              "relative error of the measured forward motion")
          .number(
              "odometry.drift_scale_y", [](SimParams& p) -> double& { return p.drift.scale_y; }, in(-1, 1), "",
              "relative error of the measured sideways motion")
          .number(
              "odometry.drift_scale_theta", [](SimParams& p) -> double& { return p.drift.scale_theta; }, in(-1, 1), "",
              "relative error of the measured rotation")
          .number(
              "odometry.drift_theta_per_m", [](SimParams& p) -> double& { return p.drift.theta_per_m; }, in(-1, 1),
              "rad/m", "heading drift per metre walked")
          .nested("sonar.", &SimParams::sonar, sonar_table())
          .flag("lola.enabled", &SimParams::lola_enabled, "serve a LoLA socket with the embedded LoLA simulator")
          .text("lola.socket", &SimParams::lola_socket, {}, "the LoLA socket to serve (/tmp/robocup on the NAO)", true)
          .number("lola.realtime_priority", &SimParams::lola_realtime_priority, in(0, 99), "",
                  "SCHED_FIFO priority of the serving thread (above hal_nao's cycle); 0: normal scheduling");
  return t;
}

SimNode::SimNode(runtime::NodeContext& ctx) : Node(ctx), p_(declare(node_table()))
{
  if (p_.camera[0]) pub_image_[0] = &publish(topics::camera_upper);
  if (p_.camera[1]) pub_image_[1] = &publish(topics::camera_lower);
  if (p_.ground_truth) pub_truth_ = &publish(topics::ground_truth);
  pub_odom_ = &publish(topics::odometry);
  pub_camera_status_ = &publish(topics::camera_status);
  subscribe(topics::sim_fault, [this](const nao::SimFault& f) { apply_fault(f); });
  // Describing: no scenario file, no renderers, no LoLA socket, no threads.
  if (!describing()) start();
  every(
      std::chrono::nanoseconds(static_cast<int64_t>(1e9 / p_.odometry_rate_hz)), [this] { publish_odometry(); },
      "nao/odometry and sim/ground_truth (camera 255) from the world");
  if (!describing()) {
    for (auto& p : pipes_) p->thread = std::thread([this, raw = p.get()] { camera_loop(*raw); });
  }
  every(
      std::chrono::seconds(1), [this] { publish_camera_status(); }, "nao/camera_status of the rendering threads");
}

void SimNode::start()
{
  try {
    // A bare name is next to the base file (config/), wherever an overlay set it.
    world_ = std::make_unique<World>(load_scenario(scenario_file(p_.scenario, params().origin())));
  } catch (const ScenarioError& e) {
    throw runtime::ParamError(params().file_of("scenario"), "scenario", e.what());
  }
  for (int cam = 0; cam < 2; ++cam) {
    if (!p_.camera[cam]) continue;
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
  odometry_ = std::make_unique<DriftingOdometry>(p_.drift);
  cycle_truth_ = std::make_unique<nao::GroundTruth>();
  cycle_truth_->obstacles().reserve(32);

  start_ns_ = runtime::now_ns();
  if (p_.lola_enabled) {
    lola_world_ = std::make_unique<WorldLola>(*world_, start_ns_, p_.loop, p_.sonar);
    lola_sim::LolaSimOptions opt;
    opt.socket_path = p_.lola_socket;
    opt.seed = static_cast<uint32_t>(world_->scenario().seed);
    opt.realtime_priority = p_.lola_realtime_priority;
    lola_ = std::make_unique<lola_sim::LolaSimulator>(opt, lola_world_.get());
    lola_->start();
  }
}

void SimNode::apply_fault(const nao::SimFault& f)
{
  // The simulated hardware misbehaves on request (the chaos runner, tests). A fault that cannot
  // be applied is named with its reason and changes nothing.
  const std::string kind = f.kind().to_string();
  const double arg = f.arg();
  auto refuse = [&](const std::string& why) {
    diag(runtime::Severity::error, "sim/fault",
         "sim/fault '" + kind + "' (arg " + std::to_string(arg) + ") ignored: " + why);
  };
  const bool lola_kind = kind.rfind("lola_", 0) == 0;
  if (lola_kind && !lola_) return refuse("the LoLA simulator is off (lola.enabled)");
  const bool needs_arg = kind != "lola_drop";
  if (needs_arg && !(std::isfinite(arg) && arg > 0 && arg <= 600000))
    return refuse("arg must be a number in (0, 600000]");
  if (kind == "lola_drop") {
    lola_->drop_client();
  } else if (kind == "lola_stall") {
    lola_->stall(std::chrono::nanoseconds(static_cast<int64_t>(arg * 1e6)));
  } else if (kind == "lola_malformed") {
    lola_->send_malformed(static_cast<int>(arg));
  } else if (kind == "lola_truncated") {
    lola_->send_truncated(static_cast<int>(arg));
  } else if (kind == "camera_stall") {
    if (f.camera() > 1 && f.camera() != 255) return refuse("camera must be 0, 1 or 255 (both)");
    const uint64_t until = runtime::now_ns() + static_cast<uint64_t>(arg * 1e6);
    bool any = false;
    for (auto& p : pipes_) {
      if (f.camera() != 255 && p->cam != f.camera()) continue;
      p->stall_until_ns = until;
      any = true;
    }
    if (!any) return refuse("that camera is not enabled");
  } else {
    return refuse("unknown kind (lola_drop, lola_stall, lola_malformed, lola_truncated, camera_stall)");
  }
  diag(runtime::Severity::info, "sim/fault " + kind,
       "injecting " + kind + (needs_arg ? " " + std::to_string(arg) : ""));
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
    st.enabled(p_.camera[cam]);
    st.device(cam == 0 ? "sim-upper" : "sim-lower");
    for (auto& p : pipes_) {
      if (p->cam != cam) continue;
      // As the camera node: streaming while a frame came within the last second (a stalled
      // camera is not streaming, and health warns "camera").
      const uint64_t last = p->last_frame_ns;
      st.streaming(!stop_ && last != 0 && now - last < 1'000'000'000ull);
      st.frames(p->frames);
      // No driver loses a rendered frame: what rendering could not keep up with is the
      // simulator's own figure, not a camera drop (health would warn "camera" on that).
      st.dropped(0);
      st.not_rendered(p->not_rendered);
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
  world_->at(scenario_time(world_->scenario(), start_ns_, now, p_.loop), odom_state_);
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
  // rendered at once, the next on its deadline again; whole periods behind are skipped (never a
  // burst) and counted as not rendered: the simulator's load, reported apart from camera drops.
  const auto period = std::chrono::nanoseconds(static_cast<int64_t>(1e9 / p_.camera_rate_hz));
  auto next = std::chrono::steady_clock::now() + (p.cam == 1 ? period / 2 : std::chrono::nanoseconds(0));
  const auto id = p.cam == 0 ? geometry::CameraId::Upper : geometry::CameraId::Lower;
  uint64_t frame = 0;  // rendered frames (the noise seed)
  uint64_t slot = 0;   // camera periods since the start: a driver's sequence number
  while (!stop_) {
    while (!stop_ && std::chrono::steady_clock::now() < next)
      std::this_thread::sleep_until(std::min(next, std::chrono::steady_clock::now() + std::chrono::milliseconds(50)));
    if (stop_) break;
    if (runtime::now_ns() < p.stall_until_ns) {
      // A stalled camera (sim/fault): no frame and no sequence number until it delivers again,
      // then on the period's grid from there.
      while (!stop_ && runtime::now_ns() < p.stall_until_ns) std::this_thread::sleep_for(std::chrono::milliseconds(10));
      next = std::chrono::steady_clock::now();
      continue;
    }
    const uint64_t stamp = runtime::now_ns();
    world_->at(scenario_time(world_->scenario(), start_ns_, stamp, p_.loop), p.state);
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
    p.last_frame_ns = stamp;
    next += period;
    ++slot;
    // Behind by whole periods: those frames are never rendered (counted, and their sequence
    // numbers skipped, as a camera's periods go on); less than a period late: render at once.
    const auto now = std::chrono::steady_clock::now();
    if (next < now) {
      const auto behind = static_cast<uint64_t>((now - next) / period);
      p.not_rendered += behind;
      slot += behind;
      next += behind * period;
    }
  }
}

}  // namespace naostack::sim
