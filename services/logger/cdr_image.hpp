// The two CDR layouts the logger reads and writes itself, without a DDS type: a camera image
// (to make its thumbnail straight from the received payload, no copy, no deserialization) and
// a thumbnail (to log and publish it). XCDR1 little-endian, as Fast DDS and Cyclone send final
// types (DESIGN.md §7); the unit tests check both against the generated serializer.
#pragma once

#include <cstddef>
#include <cstdint>

namespace naostack::logger {

inline constexpr size_t kCdrEncapsulationBytes = 4;
// nao::CameraImage: header(12) pad(4) driver_sequence(8) width(4) height(4) CameraMatrix(68)
// camera(4) data[614400]: the same bytes as the C++ struct (idl/nao.idl says why).
inline constexpr size_t kCameraImageDataOffset = 4 + 104;
inline constexpr size_t kCameraImageDataBytes = 614400;
inline constexpr size_t kCameraImageCdrBytes = kCameraImageDataOffset + kCameraImageDataBytes;

struct CameraImageView {
  uint64_t stamp_ns = 0;
  uint32_t seq = 0;
  uint64_t driver_sequence = 0;
  uint32_t camera = 0;
  uint32_t width = 0;
  uint32_t height = 0;
  const uint8_t* data = nullptr;  // width * height * 2 bytes of YUYV
};

// False (with why) for payloads that are not a little-endian CameraImage of a sane size.
bool parse_camera_image(const uint8_t* cdr, size_t n, CameraImageView& view, const char** why);

// Bytes of a nao::Thumbnail with `pixels` pixels in CDR (encapsulation included).
inline constexpr size_t thumbnail_cdr_bytes(size_t pixels)
{
  return 4 + 36 + 2 * pixels;
}
inline constexpr size_t kMaxThumbnailPixels = 19200;  // sequence bound in nao.idl

struct ThumbnailMeta {
  uint64_t stamp_ns = 0;
  uint32_t seq = 0;
  uint64_t image_stamp_ns = 0;
  uint8_t camera = 0;
  uint16_t width = 0;
  uint16_t height = 0;
};
// Writes the CDR of a thumbnail; returns its size, 0 if cap is too small or pixels too many.
size_t write_thumbnail_cdr(uint8_t* dst, size_t cap, const ThumbnailMeta& meta, const uint16_t* pixels, size_t count);
// Reads one back (tools); px points into cdr. False if malformed.
bool parse_thumbnail_cdr(const uint8_t* cdr, size_t n, ThumbnailMeta& meta, const uint8_t*& px, size_t& count);

}  // namespace naostack::logger
