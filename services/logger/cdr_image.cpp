#include "services/logger/cdr_image.hpp"

#include <cstring>

namespace naostack::logger {
namespace {

template <class T> T get(const uint8_t* p)
{
  T v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
template <class T> void put(uint8_t* p, T v)
{
  std::memcpy(p, &v, sizeof v);
}

bool little_endian_cdr(const uint8_t* cdr)
{
  return cdr[0] == 0 && cdr[1] == 1;
}

}  // namespace

bool parse_camera_image(const uint8_t* cdr, size_t n, CameraImageView& v, const char** why)
{
  if (n < kCameraImageCdrBytes) {
    if (why) *why = "CameraImage payload shorter than its fixed size";
    return false;
  }
  if (!little_endian_cdr(cdr)) {
    if (why) *why = "CameraImage payload is not little-endian CDR";
    return false;
  }
  const uint8_t* b = cdr + kCdrEncapsulationBytes;
  v.stamp_ns = get<uint64_t>(b);
  v.seq = get<uint32_t>(b + 8);
  v.driver_sequence = get<uint64_t>(b + 16);
  v.width = get<uint32_t>(b + 24);
  v.height = get<uint32_t>(b + 28);
  v.camera = get<uint32_t>(b + 100);
  v.data = cdr + kCameraImageDataOffset;
  if (v.width == 0 || v.height == 0 || static_cast<uint64_t>(v.width) * v.height * 2 > kCameraImageDataBytes) {
    if (why) *why = "CameraImage width x height does not fit its data array";
    return false;
  }
  if (v.camera > 1) {
    if (why) *why = "CameraImage camera is neither 0 (upper) nor 1 (lower)";
    return false;
  }
  return true;
}

size_t write_thumbnail_cdr(uint8_t* dst, size_t cap, const ThumbnailMeta& m, const uint16_t* px, size_t count)
{
  const size_t need = thumbnail_cdr_bytes(count);
  if (count > kMaxThumbnailPixels || cap < need) return 0;
  dst[0] = 0;
  dst[1] = 1;  // CDR_LE
  dst[2] = 0;
  dst[3] = 0;
  uint8_t* b = dst + 4;
  std::memset(b, 0, 36);
  put<uint64_t>(b, m.stamp_ns);
  put<uint32_t>(b + 8, m.seq);
  put<uint64_t>(b + 16, m.image_stamp_ns);  // aligned to 8
  b[24] = m.camera;
  put<uint16_t>(b + 26, m.width);
  put<uint16_t>(b + 28, m.height);
  put<uint32_t>(b + 32, static_cast<uint32_t>(count));
  if (count) std::memcpy(b + 36, px, count * 2);
  return need;
}

bool parse_thumbnail_cdr(const uint8_t* cdr, size_t n, ThumbnailMeta& m, const uint8_t*& px, size_t& count)
{
  if (n < thumbnail_cdr_bytes(0) || !little_endian_cdr(cdr)) return false;
  const uint8_t* b = cdr + 4;
  m.stamp_ns = get<uint64_t>(b);
  m.seq = get<uint32_t>(b + 8);
  m.image_stamp_ns = get<uint64_t>(b + 16);
  m.camera = b[24];
  m.width = get<uint16_t>(b + 26);
  m.height = get<uint16_t>(b + 28);
  count = get<uint32_t>(b + 32);
  if (count > kMaxThumbnailPixels || n < thumbnail_cdr_bytes(count)) return false;
  if (static_cast<size_t>(m.width) * m.height != count) return false;
  px = b + 36;
  return true;
}

}  // namespace naostack::logger
