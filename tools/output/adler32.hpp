// The Adler-32 checksum of a zlib stream (RFC 1950), with SSE2 where the
// target has it (a portable loop elsewhere, or with FOUNTAIN_PORTABLE_KERNELS;
// the same value): zlib's own loop was a tenth of a preview's PNG encoding.
#pragma once

#include <cstddef>
#include <cstdint>

namespace fountain::output {

// The checksum of `bytes` after those that gave `adler` (1 for none), as
// zlib's adler32(adler, data, bytes).
uint32_t adler32(uint32_t adler, const uint8_t* data, size_t bytes);

}  // namespace fountain::output
