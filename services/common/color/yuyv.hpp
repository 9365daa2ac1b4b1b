// A read-only view of a YUYV (YCbCr 4:2:2) image: bytes Y1 Cb Y2 Cr, two camera pixels per
// macro-pixel, row-major (DESIGN.md §6 "Cameras"). Shared by the perception libraries so they
// all index the camera bytes the same way; no copies, no allocation.
#pragma once

#include <cstddef>
#include <cstdint>

namespace naostack::color {

struct YuyvView {
  const uint8_t* data = nullptr;
  int width = 0;   // camera pixels (even)
  int height = 0;  // rows
  int stride = 0;  // bytes per row; 0 means width * 2

  YuyvView() = default;
  YuyvView(const uint8_t* d, int w, int h, int s = 0) : data(d), width(w), height(h), stride(s ? s : w * 2) {}

  bool valid() const { return data != nullptr && width > 0 && height > 0 && (width % 2) == 0 && stride >= width * 2; }
  size_t bytes() const { return static_cast<size_t>(stride) * static_cast<size_t>(height); }
  const uint8_t* row(int r) const { return data + static_cast<ptrdiff_t>(r) * stride; }
  // Luma of camera pixel (x, r); each pixel has its own.
  uint8_t y(int x, int r) const { return row(r)[x * 2]; }
  // Chroma is shared by the two pixels of a macro-pixel.
  uint8_t cb(int x, int r) const { return row(r)[(x & ~1) * 2 + 1]; }
  uint8_t cr(int x, int r) const { return row(r)[(x & ~1) * 2 + 3]; }
};

}  // namespace naostack::color
