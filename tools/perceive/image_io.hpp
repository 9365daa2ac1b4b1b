// Image loading for naostack-perceive and tests: PNG/JPEG (any format OpenCV reads) converted to
// YUYV as the NAO camera delivers it (BT.601 full range, chroma averaged over each macro-pixel),
// or raw YUYV bytes as they come from V4L2 / a log.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace naostack::perceive {

struct YuyvImage {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> data;  // width * height * 2 bytes
};

// BGR (8-bit, 3 channels) -> YUYV. Odd widths lose their last column.
YuyvImage bgr_to_yuyv(const cv::Mat& bgr);
// YUYV -> BGR, for overlays.
cv::Mat yuyv_to_bgr(const YuyvImage& img);
// Loads path: raw YUYV when width/height are given (the file must hold width*height*2 bytes),
// otherwise any image OpenCV decodes. Throws std::runtime_error naming the file and the problem.
YuyvImage load_image(const std::filesystem::path& path, int raw_width = 0, int raw_height = 0);

}  // namespace naostack::perceive
