#include "tools/perceive/image_io.hpp"

#include <fstream>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace naostack::perceive {

YuyvImage bgr_to_yuyv(const cv::Mat& bgr)
{
  if (bgr.empty() || bgr.type() != CV_8UC3) throw std::runtime_error("expected an 8-bit 3-channel image");
  cv::Mat ycrcb;
  cv::cvtColor(bgr, ycrcb, cv::COLOR_BGR2YCrCb);  // channel order Y, Cr, Cb
  YuyvImage out;
  out.width = bgr.cols & ~1;
  out.height = bgr.rows;
  out.data.resize(static_cast<size_t>(out.width) * out.height * 2);
  for (int r = 0; r < out.height; ++r) {
    const auto* in = ycrcb.ptr<cv::Vec3b>(r);
    uint8_t* o = &out.data[static_cast<size_t>(r) * out.width * 2];
    for (int x = 0; x < out.width; x += 2, o += 4) {
      const cv::Vec3b& a = in[x];
      const cv::Vec3b& b = in[x + 1];
      o[0] = a[0];
      o[1] = static_cast<uint8_t>((a[2] + b[2] + 1) / 2);
      o[2] = b[0];
      o[3] = static_cast<uint8_t>((a[1] + b[1] + 1) / 2);
    }
  }
  return out;
}

cv::Mat yuyv_to_bgr(const YuyvImage& img)
{
  cv::Mat yuyv(img.height, img.width, CV_8UC2, const_cast<uint8_t*>(img.data.data()));
  cv::Mat bgr;
  cv::cvtColor(yuyv, bgr, cv::COLOR_YUV2BGR_YUYV);
  return bgr;
}

YuyvImage load_image(const std::filesystem::path& path, int raw_width, int raw_height)
{
  if (raw_width > 0 || raw_height > 0) {
    if (raw_width <= 0 || raw_height <= 0 || raw_width % 2) {
      throw std::runtime_error(path.string() + ": raw YUYV needs an even width and a height, got " +
                               std::to_string(raw_width) + "x" + std::to_string(raw_height));
    }
    std::ifstream f(path, std::ios::binary);
    if (!f) throw std::runtime_error(path.string() + ": cannot open");
    YuyvImage out;
    out.width = raw_width;
    out.height = raw_height;
    const size_t want = static_cast<size_t>(raw_width) * raw_height * 2;
    out.data.resize(want);
    f.read(reinterpret_cast<char*>(out.data.data()), static_cast<std::streamsize>(want));
    if (static_cast<size_t>(f.gcount()) != want) {
      throw std::runtime_error(path.string() + ": raw YUYV " + std::to_string(raw_width) + "x" +
                               std::to_string(raw_height) + " needs " + std::to_string(want) + " bytes, file has " +
                               std::to_string(f.gcount()));
    }
    return out;
  }
  const cv::Mat bgr = cv::imread(path.string(), cv::IMREAD_COLOR);
  if (bgr.empty()) throw std::runtime_error(path.string() + ": not an image OpenCV can read (or missing)");
  if (bgr.cols < 2) throw std::runtime_error(path.string() + ": image narrower than 2 pixels");
  return bgr_to_yuyv(bgr);
}

}  // namespace naostack::perceive
