// CRC32C (Castagnoli), the checksum of every log block (docs/log_format.md). Hardware CRC
// (SSE4.2 crc32) where the CPU has it, a table-driven fallback otherwise: same result.
#pragma once

#include <cstddef>
#include <cstdint>

namespace naostack::logger {

// CRC32C of data, continuing from crc (0 to start). crc32c("123456789") == 0xE3069283.
uint32_t crc32c(const void* data, size_t size, uint32_t crc = 0);
// The portable table version (tests compare both).
uint32_t crc32c_portable(const void* data, size_t size, uint32_t crc = 0);

}  // namespace naostack::logger
