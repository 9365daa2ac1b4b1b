// Thumbnails of YUYV camera images, the two steps of paper §4.2.
//
// A "pixel" of the paper is one YUYV macro-pixel: the 4 bytes Y1 Cb Y2 Cr of two camera pixels.
//  step 1: average blocks of block_x x block_y macro-pixels (8 x 8 = 16 x 8 camera pixels),
//          line after line with the sums of block_y lines buffered ("we process line after line
//          of the image buffering the results for eight lines", §4.2), never block by block;
//  step 2: keep one luma (Y1) and pack Y>>2, Cb>>3, Cr>>3 (6/5/5 bits) into 16 bits.
// 640x480 YUYV (614,400 bytes) -> 40x60 pixels x 2 bytes = 4,800 bytes: 128x smaller. A thumbnail
// pixel stands for 16x8 camera pixels, so it is shown twice as wide as high.
//
// Implementations: AVX2, SSE2 (what the NAO V6's Atom runs) and a portable row version whose
// plain loops over 16-bit lanes compile to NEON on ARM; all give bit-identical results to the
// straightforward block-by-block reference.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>

namespace naostack::logger {

// Packs averaged Y, Cb, Cr (0..255) into 6/5/5 bits.
inline uint16_t pack655(unsigned y, unsigned cb, unsigned cr)
{
  return static_cast<uint16_t>(((y >> 2) << 10) | ((cb >> 3) << 5) | (cr >> 3));
}
// The inverse, at the centre of each quantisation step (for viewers and exports).
inline void unpack655(uint16_t p, uint8_t& y, uint8_t& cb, uint8_t& cr)
{
  y = static_cast<uint8_t>(((p >> 10) << 2) | 2);
  cb = static_cast<uint8_t>((((p >> 5) & 31u) << 3) | 4);
  cr = static_cast<uint8_t>(((p & 31u) << 3) | 4);
}

// The straightforward definition, block after block (the test oracle, not for the robot).
// Each output pixel: Y1, Cb, Cr each averaged over the block with rounding ((sum + n/2) / n).
void thumbnail_reference(const uint8_t* yuyv, size_t stride_bytes, int width_px, int height_px, int block_x,
                         int block_y, uint16_t* out);

enum class ThumbnailImpl { automatic, portable, sse2, avx2 };
const char* to_string(ThumbnailImpl impl);
// The best implementation this CPU supports.
ThumbnailImpl best_thumbnail_impl();

// Makes thumbnails of frames of one size; holds the line accumulator, so make() allocates
// nothing. Not thread-safe: one per camera.
class Thumbnailer {
public:
  // Throws std::invalid_argument when the frame size is not a whole number of blocks.
  Thumbnailer(int width_px, int height_px, int block_x = 8, int block_y = 8,
              ThumbnailImpl impl = ThumbnailImpl::automatic);
  int width() const { return out_w_; }   // thumbnail pixels per row
  int height() const { return out_h_; }  // thumbnail rows
  size_t pixels() const { return static_cast<size_t>(out_w_) * static_cast<size_t>(out_h_); }
  ThumbnailImpl impl() const { return impl_; }
  // yuyv: height_px rows of stride_bytes (>= width_px * 2); out: pixels() values.
  void make(const uint8_t* yuyv, size_t stride_bytes, uint16_t* out);

private:
  void reduce_and_pack(uint16_t* out_row);
  int w_px_, h_px_, bx_, by_, out_w_, out_h_;
  size_t row_bytes_;
  ThumbnailImpl impl_;
  std::unique_ptr<uint16_t[]> acc_;  // row_bytes_ vertical sums of block_y lines
};

}  // namespace naostack::logger
