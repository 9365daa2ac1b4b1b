#include "services/logger/thumbnail.hpp"

#include <cstring>
#include <vector>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define NAOSTACK_THUMB_X86 1
#endif

namespace naostack::logger {

void thumbnail_reference(const uint8_t* yuyv, size_t stride, int width_px, int height_px, int bx, int by, uint16_t* out)
{
  const int out_w = width_px / 2 / bx;
  const int out_h = height_px / by;
  const unsigned n = static_cast<unsigned>(bx * by);
  for (int ty = 0; ty < out_h; ++ty) {
    for (int tx = 0; tx < out_w; ++tx) {
      unsigned sy = 0, scb = 0, scr = 0;
      for (int y = 0; y < by; ++y) {
        const uint8_t* row = yuyv + static_cast<size_t>(ty * by + y) * stride;
        for (int x = 0; x < bx; ++x) {
          const uint8_t* m = row + static_cast<size_t>(tx * bx + x) * 4;  // one macro-pixel
          sy += m[0];
          scb += m[1];
          scr += m[3];
        }
      }
      out[ty * out_w + tx] = pack655((sy + n / 2) / n, (scb + n / 2) / n, (scr + n / 2) / n);
    }
  }
}

const char* to_string(ThumbnailImpl impl)
{
  switch (impl) {
    case ThumbnailImpl::automatic:
      return "automatic";
    case ThumbnailImpl::portable:
      return "portable";
    case ThumbnailImpl::sse2:
      return "sse2";
    case ThumbnailImpl::avx2:
      return "avx2";
  }
  return "?";
}

ThumbnailImpl best_thumbnail_impl()
{
#ifdef NAOSTACK_THUMB_X86
  if (__builtin_cpu_supports("avx2")) return ThumbnailImpl::avx2;
  return ThumbnailImpl::sse2;
#else
  return ThumbnailImpl::portable;
#endif
}

namespace {

// Vertical accumulation of one line into 16-bit lanes (a lane per byte of the line).
void accumulate_portable(uint16_t* __restrict acc, const uint8_t* __restrict row, size_t n, bool first)
{
  if (first) {
    for (size_t i = 0; i < n; ++i) acc[i] = row[i];
  } else {
    for (size_t i = 0; i < n; ++i) acc[i] = static_cast<uint16_t>(acc[i] + row[i]);
  }
}

#ifdef NAOSTACK_THUMB_X86
void accumulate_sse2(uint16_t* acc, const uint8_t* row, size_t n, bool first)
{
  const __m128i zero = _mm_setzero_si128();
  size_t i = 0;
  for (; i + 16 <= n; i += 16) {
    const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(row + i));
    __m128i lo = _mm_unpacklo_epi8(v, zero);
    __m128i hi = _mm_unpackhi_epi8(v, zero);
    auto* a = reinterpret_cast<__m128i*>(acc + i);
    if (!first) {
      lo = _mm_add_epi16(lo, _mm_loadu_si128(a));
      hi = _mm_add_epi16(hi, _mm_loadu_si128(a + 1));
    }
    _mm_storeu_si128(a, lo);
    _mm_storeu_si128(a + 1, hi);
  }
  accumulate_portable(acc + i, row + i, n - i, first);
}

// Two lines at once (still line after line): half the accumulator loads and stores.
void accumulate2_sse2(uint16_t* acc, const uint8_t* r0, const uint8_t* r1, size_t n, bool first)
{
  const __m128i zero = _mm_setzero_si128();
  size_t i = 0;
  for (; i + 16 <= n; i += 16) {
    const __m128i v0 = _mm_loadu_si128(reinterpret_cast<const __m128i*>(r0 + i));
    const __m128i v1 = _mm_loadu_si128(reinterpret_cast<const __m128i*>(r1 + i));
    __m128i lo = _mm_add_epi16(_mm_unpacklo_epi8(v0, zero), _mm_unpacklo_epi8(v1, zero));
    __m128i hi = _mm_add_epi16(_mm_unpackhi_epi8(v0, zero), _mm_unpackhi_epi8(v1, zero));
    auto* a = reinterpret_cast<__m128i*>(acc + i);
    if (!first) {
      lo = _mm_add_epi16(lo, _mm_loadu_si128(a));
      hi = _mm_add_epi16(hi, _mm_loadu_si128(a + 1));
    }
    _mm_storeu_si128(a, lo);
    _mm_storeu_si128(a + 1, hi);
  }
  accumulate_portable(acc + i, r0 + i, n - i, first);
  accumulate_portable(acc + i, r1 + i, n - i, false);
}

__attribute__((target("avx2"))) void accumulate2_avx2(uint16_t* acc, const uint8_t* r0, const uint8_t* r1, size_t n,
                                                      bool first)
{
  size_t i = 0;
  for (; i + 16 <= n; i += 16) {
    __m256i a0 = _mm256_add_epi16(_mm256_cvtepu8_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(r0 + i))),
                                  _mm256_cvtepu8_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(r1 + i))));
    auto* a = reinterpret_cast<__m256i*>(acc + i);
    if (!first) a0 = _mm256_add_epi16(a0, _mm256_loadu_si256(a));
    _mm256_storeu_si256(a, a0);
  }
  accumulate_portable(acc + i, r0 + i, n - i, first);
  accumulate_portable(acc + i, r1 + i, n - i, false);
}

__attribute__((target("avx2"))) void accumulate_avx2(uint16_t* acc, const uint8_t* row, size_t n, bool first)
{
  size_t i = 0;
  for (; i + 32 <= n; i += 32) {
    __m256i a0 = _mm256_cvtepu8_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(row + i)));
    __m256i a1 = _mm256_cvtepu8_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(row + i + 16)));
    auto* a = reinterpret_cast<__m256i*>(acc + i);
    if (!first) {
      a0 = _mm256_add_epi16(a0, _mm256_loadu_si256(a));
      a1 = _mm256_add_epi16(a1, _mm256_loadu_si256(a + 1));
    }
    _mm256_storeu_si256(a, a0);
    _mm256_storeu_si256(a + 1, a1);
  }
  accumulate_portable(acc + i, row + i, n - i, first);
}

// Sums 8 macro-pixels (32 lanes of 16 bits, 4 channels interleaved) into 4 channel sums.
inline __m128i block_sum8_sse2(const uint16_t* p)
{
  const auto* v = reinterpret_cast<const __m128i*>(p);
  __m128i s = _mm_add_epi16(_mm_add_epi16(_mm_loadu_si128(v), _mm_loadu_si128(v + 1)),
                            _mm_add_epi16(_mm_loadu_si128(v + 2), _mm_loadu_si128(v + 3)));
  return _mm_add_epi16(s, _mm_srli_si128(s, 8));  // lanes 0..3: Y1, Cb, Y2, Cr
}
#endif

}  // namespace

Thumbnailer::Thumbnailer(int width_px, int height_px, int block_x, int block_y, ThumbnailImpl impl)
    : w_px_(width_px), h_px_(height_px), bx_(block_x), by_(block_y)
{
  if (width_px <= 0 || height_px <= 0 || block_x <= 0 || block_y <= 0 || width_px % 2 != 0) {
    throw std::invalid_argument("thumbnail: bad frame " + std::to_string(width_px) + "x" + std::to_string(height_px) +
                                " or block " + std::to_string(block_x) + "x" + std::to_string(block_y));
  }
  if ((width_px / 2) % block_x != 0 || height_px % block_y != 0) {
    throw std::invalid_argument("thumbnail: a " + std::to_string(width_px) + "x" + std::to_string(height_px) +
                                " frame is not a whole number of " + std::to_string(block_x) + "x" +
                                std::to_string(block_y) + " macro-pixel blocks");
  }
  // 16-bit lanes hold block_y lines of 255 and, in the reduction, block_x * block_y values.
  if (block_x * block_y * 255 > 65535) {
    throw std::invalid_argument("thumbnail: block " + std::to_string(block_x) + "x" + std::to_string(block_y) +
                                " too large (at most 257 macro-pixels)");
  }
  out_w_ = width_px / 2 / block_x;
  out_h_ = height_px / block_y;
  row_bytes_ = static_cast<size_t>(width_px) * 2;
  impl_ = impl == ThumbnailImpl::automatic ? best_thumbnail_impl() : impl;
#ifdef NAOSTACK_THUMB_X86
  if (impl_ == ThumbnailImpl::avx2 && !__builtin_cpu_supports("avx2")) {
    throw std::invalid_argument("thumbnail: this CPU has no AVX2");
  }
#else
  if (impl_ != ThumbnailImpl::portable) throw std::invalid_argument("thumbnail: SSE2/AVX2 need an x86 CPU");
#endif
  acc_.reset(new uint16_t[row_bytes_ + 16]());
}

void Thumbnailer::reduce_and_pack(uint16_t* out)
{
  const unsigned n = static_cast<unsigned>(bx_ * by_);
  const uint16_t* acc = acc_.get();
#ifdef NAOSTACK_THUMB_X86
  if (impl_ != ThumbnailImpl::portable && bx_ == 8 && n == 64) {
    // The paper's 8x8 case: SIMD block sums, rounding shift by 6.
    alignas(16) uint16_t s[8];
    for (int tx = 0; tx < out_w_; ++tx) {
      __m128i v = block_sum8_sse2(acc + static_cast<size_t>(tx) * 32);
      v = _mm_srli_epi16(_mm_add_epi16(v, _mm_set1_epi16(32)), 6);
      _mm_store_si128(reinterpret_cast<__m128i*>(s), v);
      out[tx] = pack655(s[0], s[1], s[3]);
    }
    return;
  }
#endif
  for (int tx = 0; tx < out_w_; ++tx) {
    unsigned c[4] = {0, 0, 0, 0};
    const uint16_t* p = acc + static_cast<size_t>(tx) * static_cast<size_t>(bx_) * 4;
    for (int m = 0; m < bx_; ++m) {
      c[0] += p[m * 4 + 0];
      c[1] += p[m * 4 + 1];
      c[3] += p[m * 4 + 3];
    }
    out[tx] = pack655((c[0] + n / 2) / n, (c[1] + n / 2) / n, (c[3] + n / 2) / n);
  }
}

void Thumbnailer::make(const uint8_t* yuyv, size_t stride, uint16_t* out)
{
  if (stride < row_bytes_) {
    throw std::invalid_argument("thumbnail: stride " + std::to_string(stride) + " smaller than a row of " +
                                std::to_string(row_bytes_) + " bytes");
  }
  uint16_t* acc = acc_.get();
#ifdef NAOSTACK_THUMB_X86
  if (by_ % 2 == 0 && impl_ != ThumbnailImpl::portable) {
    // Pairs of lines never straddle a block row when block_y is even.
    for (int y = 0; y < h_px_; y += 2) {
      const uint8_t* r0 = yuyv + static_cast<size_t>(y) * stride;
      const bool first = y % by_ == 0;
      if (impl_ == ThumbnailImpl::avx2)
        accumulate2_avx2(acc, r0, r0 + stride, row_bytes_, first);
      else
        accumulate2_sse2(acc, r0, r0 + stride, row_bytes_, first);
      if (y % by_ == by_ - 2) reduce_and_pack(out + static_cast<size_t>(y / by_) * static_cast<size_t>(out_w_));
    }
    return;
  }
#endif
  for (int y = 0; y < h_px_; ++y) {
    const uint8_t* row = yuyv + static_cast<size_t>(y) * stride;
    const bool first = y % by_ == 0;
    switch (impl_) {
#ifdef NAOSTACK_THUMB_X86
      case ThumbnailImpl::avx2:
        accumulate_avx2(acc, row, row_bytes_, first);
        break;
      case ThumbnailImpl::sse2:
        accumulate_sse2(acc, row, row_bytes_, first);
        break;
#endif
      default:
        accumulate_portable(acc, row, row_bytes_, first);
        break;
    }
    if (y % by_ == by_ - 1) reduce_and_pack(out + static_cast<size_t>(y / by_) * static_cast<size_t>(out_w_));
  }
}

}  // namespace naostack::logger
