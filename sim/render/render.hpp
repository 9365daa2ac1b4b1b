// Renders the world as the NAO's cameras see it (640x480 YUYV, bytes Y1 Cb Y2 Cr) and computes the
// per-frame ground truth. Per-pixel ray casting: each pixel's ray is linear in (column, row), hits
// the ground (a 1 cm label map of carpets and lines), the venue walls with a crowd, or one of the
// solids (goals, boards, robots as boxes, the ball), which are drawn only inside their projected
// bounding boxes with a depth test. Lighting gain, seeded sensor noise, white balance and an
// optional motion blur follow the scenario. Deterministic: same world, state and frame index give
// the same bytes. No DDS; preallocated, so render() does not allocate after the first frame.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "services/common/geometry/geometry.hpp"
#include "sim/world/world.hpp"

namespace naostack::sim {

struct ObstacleTruth {
  uint32_t id = 0;
  Eigen::Vector2d position_field{0, 0};  // world/field frame
  Eigen::Vector2d position_robot{0, 0};  // relative to our robot
  bool in_image = false;                 // its projection overlaps the image
  Eigen::Vector2d foot_image{0, 0};      // projection of its ground position (may be outside)
  std::array<float, 4> bbox_px{};        // left, top, right, bottom, clipped to the image
  float visible_height_px = 0;           // bottom - top of the clipped box
  RobotPose posture = RobotPose::Standing;
};

struct GroundTruthFrame {
  Pose2 robot;
  Eigen::Vector2d ball{0, 0};
  std::vector<ObstacleTruth> obstacles;
  // Per column: first row (from the top) whose pixel centre lies on the own carpet, i.e. the row
  // just below the field's edge; -1 if the carpet reaches above the image, height if the column
  // shows no own carpet. Occlusion by robots or goals is ignored (the edge's projection).
  std::vector<int16_t> boundary_row;
  // Per column: 1 if a solid (robot, goal, person, furniture, board) nearer than the carpet hides
  // the pixel at boundary_row (0 <= row < height), else 0. Shadows and light hide nothing.
  std::vector<uint8_t> boundary_hidden;
};

class Renderer {
public:
  explicit Renderer(const World& world, int width = 640, int height = 480);

  int width() const { return width_; }
  int height() const { return height_; }
  size_t frame_bytes() const { return static_cast<size_t>(width_) * static_cast<size_t>(height_) * 2; }

  // Renders the view of camera matrix cm (relative to the ground under our robot, as
  // World::camera_matrix gives it) at state s into out (frame_bytes() bytes). frame_index seeds
  // the sensor noise (use a different one per camera and frame).
  void render(const WorldState& s, const geometry::CameraMatrix& cm, uint64_t frame_index, uint8_t* out);
  // Ground truth of that view.
  void ground_truth(const WorldState& s, const geometry::CameraMatrix& cm, GroundTruthFrame& gt);

  // Screen rectangle (columns c0..c1, rows r0..r1, clipped) a solid may cover; false if none.
  bool screen_rect(const Solid& sd, const Eigen::Isometry3d& world_to_cam, const geometry::Intrinsics& in, int& c0,
                   int& c1, int& r0, int& r1) const;

private:
  void build_ground();
  void cast_shadows();
  void bake_static_shadows();
  template <class Span, class Cell> void shadow_of(const Solid& sd, Span&& span, Cell&& cell) const;
  void shade_ground(int m, int& yy, int& u, int& v) const;
  void jpeg_blocks(int step);
  void background(const Eigen::Vector3d& o, const Eigen::Vector3d& a, const Eigen::Vector3d& bu,
                  const Eigen::Vector3d& bv);
  void draw_solid(const Solid& sd, const Eigen::Isometry3d& cam_to_world, const geometry::CameraMatrix& cm,
                  const Eigen::Vector3d& o, const Eigen::Vector3d& a, const Eigen::Vector3d& bu,
                  const Eigen::Vector3d& bv);
  void draw_ellipsoid(const Solid& sd, const Eigen::Vector3d& o, const Eigen::Vector3d& a, const Eigen::Vector3d& bu,
                      const Eigen::Vector3d& bv, int c0, int c1, int r0, int r1);
  void blur_rows(int length);
  struct WallCache {
    uint64_t key = 0, hash = 0;
    bool valid = false;
  };
  void wall_colour(const Eigen::Vector3d& p, bool x_wall, uint8_t* yuv, WallCache& cache) const;

  const World& world_;
  int width_, height_;
  std::vector<uint8_t> yuv_;    // 3 bytes per pixel before packing
  std::vector<float> depth_;    // ray parameter of the nearest hit per pixel
  std::vector<int16_t> noise_;  // seeded gaussian table, luma DN * 4
  std::vector<Solid> solids_;
  std::vector<int32_t> row_sum_;
  std::vector<int8_t> jitter_;  // carpet texture (luma offsets)
  std::array<Yuv, 5> label_colour_{};
  std::array<Yuv, 13> palette_{};
  Yuv ceiling_ = yuv_from_rgb(200, 200, 190);
  // look (Scenario::look): the baked ground (1 cm cells like the label map, in 8x8 tiles: carpet
  // texture, mowing stripes, worn lines, sun patches) with the floor shadows of this frame, the
  // light.
  struct GroundCell {
    uint8_t y, u, v, shade;  // shade: this frame's floor shadow, 0 lit .. 255 full shadow
  };
  std::vector<GroundCell> ground_;  // one cache line holds colour and shadow of 16 cells
  bool shadows_ = false;
  int shade_k_ = 0, shade_c_ = 0;  // shadow strength in 1/256: luma, chroma
  int sh_cols_ = 0, sh_rows_ = 0;
  std::vector<std::array<int, 3>> shadow_spans_;  // row, first and last column written this frame
  Eigen::Vector3d light_{0, 0, 1};                // towards the key light
  std::vector<std::array<int, 4>> rects_;         // per solid: screen rectangle (ground truth)
};

}  // namespace naostack::sim
