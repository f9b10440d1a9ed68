// Internal to src/io: byte order of binary files.
#pragma once

#include <cstdint>
#include <cstring>
#include <type_traits>

namespace metricsfm::io_detail {

// Reverses the bytes of any 1, 2, 4 or 8 byte value (big-endian files on a little-endian host).
template <typename T>
T SwapBytes(T v) {
  if constexpr (sizeof(T) == 1) {
    return v;
  } else {
    using U = std::conditional_t<sizeof(T) == 2, std::uint16_t,
                                 std::conditional_t<sizeof(T) == 4, std::uint32_t, std::uint64_t>>;
    U u;
    std::memcpy(&u, &v, sizeof(T));
    if constexpr (sizeof(T) == 2) u = __builtin_bswap16(u);
    else if constexpr (sizeof(T) == 4) u = __builtin_bswap32(u);
    else u = __builtin_bswap64(u);
    std::memcpy(&v, &u, sizeof(T));
    return v;
  }
}

}  // namespace metricsfm::io_detail
