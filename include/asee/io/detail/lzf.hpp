// SPDX-License-Identifier: MIT
// A bounded LZF decompressor (the format of liblzf, used by PCD binary_compressed).
// Every read and write is checked against the buffer sizes; malformed input returns false.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

namespace asee::io::detail {

/// An LZF stream expands at most this many times (a 3-byte back reference yields 264 bytes).
constexpr std::size_t kLzfMaxRatio = 88;

/// Decompress `in_len` bytes of LZF into exactly `out_len` bytes at `out`. Returns false when the
/// stream is malformed (a literal or back reference running past either buffer, a reference before
/// the output start) or does not produce exactly `out_len` bytes.
inline bool lzf_decompress(const std::uint8_t* in, std::size_t in_len, std::uint8_t* out, std::size_t out_len) {
  std::size_t ip = 0, op = 0;
  while (ip < in_len) {
    const unsigned ctrl = in[ip++];
    if (ctrl < 32) {  // literal run of ctrl + 1 bytes
      const std::size_t len = ctrl + 1;
      if (len > in_len - ip || len > out_len - op) return false;
      std::memcpy(out + op, in + ip, len);
      ip += len;
      op += len;
    } else {  // back reference: length (ctrl >> 5) [+ extra byte] + 2, offset 13 bits + 1
      std::size_t len = ctrl >> 5;
      if (len == 7) {
        if (ip >= in_len) return false;
        len += in[ip++];
      }
      if (ip >= in_len) return false;
      const std::size_t back = ((static_cast<std::size_t>(ctrl & 0x1f) << 8) | in[ip++]) + 1;
      len += 2;
      if (back > op || len > out_len - op) return false;
      // out[op + k] = out[op - back + k] in order. A reference closer than its length repeats
      // itself, so copy it in steps of at most `back` bytes: each step reads only bytes already
      // written, and never the bytes it writes.
      for (std::size_t done = 0; done < len;) {
        const std::size_t n = back < len - done ? back : len - done;
        std::memcpy(out + op + done, out + op - back + done, n);
        done += n;
      }
      op += len;
    }
  }
  return op == out_len;
}

}  // namespace asee::io::detail
