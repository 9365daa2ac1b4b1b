// naostack samples as Foxglove's own message types (https://docs.foxglove.dev/docs/visualization/
// message-schemas), JSON-encoded, so Foxglove's Image and 3D panels draw them without extensions:
//   thumbnail, camera image      -> foxglove.RawImage (rgb8 / yuyv)
//   field boundary + obstacles   -> foxglove.ImageAnnotations (camera pixels, or thumbnail pixels)
//   obstacle model, ground truth -> foxglove.SceneUpdate (robot-relative frame, field frame)
// Plain C++ on the generated types, no DDS. Each schema is the JSON schema of the fields sent
// (Foxglove reads `data` as base64 bytes because its schema says contentEncoding base64).
#pragma once

#include <cstdint>
#include <string>

#include "nao.h"

namespace naostack::foxglove {

inline constexpr const char* kRawImage = "foxglove.RawImage";
inline constexpr const char* kImageAnnotations = "foxglove.ImageAnnotations";
inline constexpr const char* kSceneUpdate = "foxglove.SceneUpdate";

// The JSON schema text of one of the three names above; throws std::invalid_argument otherwise.
const std::string& json_schema(const std::string& schema_name);

// frame ids: "<robot>/camera/upper|lower" for images, "<robot>" (robot-relative, x forward, y left)
// and "field" (SPL field frame) for scenes.
std::string camera_frame(const std::string& robot, unsigned camera);

// A thumbnail as rgb8, each thumbnail pixel twice (it stands for 16x8 camera pixels), so it shows
// with the camera image's aspect: 40x60 becomes 80x60.
std::string thumbnail_image(const nao::Thumbnail& t, const std::string& robot);
// A camera image as it came (YUYV is Foxglove's "yuyv").
std::string camera_image(const nao::CameraImage& i, const std::string& robot);

// The newest field boundary and visual obstacles of one camera drawn on its image: the hull as a
// line strip, the spots as points, each obstacle's foot as a circle with its width and height as
// text. scale: output pixels per camera pixel (1 for the camera image, 1/8 for its thumbnail).
// Either may be null.
std::string image_annotations(const nao::FieldBoundary* boundary, const nao::VisualObstacles* obstacles, double scale_x,
                              double scale_y, uint64_t stamp_ns);

// The fused obstacles as cylinders (diameter from the covariance, at least 0.2 m) in the robot's
// frame, and the robot itself as a cube at its origin.
std::string obstacle_scene(const nao::ObstacleModel& m, const std::string& robot);
// The simulator's truth on the field: the robot (cube and heading arrow), the ball (sphere), the
// obstacles (cylinders), in frame "field".
std::string ground_truth_scene(const nao::GroundTruth& g, const std::string& robot);

}  // namespace naostack::foxglove
