// SPDX-License-Identifier: MIT
// read_file_bytes: read a whole file into memory with a size cap and one-line errors
// ("cannot open 'x.pcd': No such file or directory"). Never throws.
#pragma once

#include "asee/io/read_result.hpp"

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <new>
#include <string>
#include <sys/stat.h>
#include <vector>

namespace asee::io {

/// Default cap on a file read into memory: 2 GiB.
constexpr std::size_t kDefaultMaxFileBytes = std::size_t(2) << 30;

/// Read the file at `path` into `out` (replaced). Fails on a missing or unreadable file, a
/// directory, a read error, or a file larger than `max_bytes`. An empty file is ok (out empty).
inline ReadResult read_file_bytes(const std::string& path, std::vector<std::uint8_t>& out,
                                  std::size_t max_bytes = kDefaultMaxFileBytes) {
  out.clear();
  const std::string q = "'" + path + "'";
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    const int err = errno;
    return ReadResult::failure("cannot open " + q + ": " + std::strerror(err));
  }
  if (S_ISDIR(st.st_mode)) return ReadResult::failure("cannot read " + q + ": is a directory");
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) {
    const int err = errno;
    return ReadResult::failure("cannot open " + q + ": " + std::strerror(err));
  }
  ReadResult result = ReadResult::success();
#if defined(__cpp_exceptions)
  try {
#endif
    if (S_ISREG(st.st_mode) && st.st_size > 0) {
      if (static_cast<std::uint64_t>(st.st_size) > max_bytes) {
        std::fclose(f);
        return ReadResult::failure(q + " is " + std::to_string(st.st_size) + " bytes, more than the cap of " +
                                   std::to_string(max_bytes));
      }
      out.reserve(static_cast<std::size_t>(st.st_size));
    }
    constexpr std::size_t kChunk = std::size_t(1) << 20;
    for (;;) {
      const std::size_t old = out.size();
      const std::size_t want = (max_bytes - old < kChunk) ? max_bytes - old + 1 : kChunk;  // +1 detects overflow
      out.resize(old + want);
      const std::size_t got = std::fread(out.data() + old, 1, want, f);
      out.resize(old + got);
      if (out.size() > max_bytes) {
        result = ReadResult::failure(q + " is larger than the cap of " + std::to_string(max_bytes) + " bytes");
        break;
      }
      if (got < want) {
        if (std::ferror(f)) {
          const int err = errno;
          result = ReadResult::failure("read error in " + q + ": " + std::strerror(err));
        }
        break;
      }
    }
#if defined(__cpp_exceptions)
  } catch (const std::bad_alloc&) {
    result = ReadResult::failure("out of memory reading " + q);
  }
#endif
  std::fclose(f);
  if (!result.ok) out.clear();
  return result;
}

namespace detail {
/// Shared body of the read_*_file functions: read bytes, run `parse(data, size, out)`,
/// prefix a failure with the path.
template <class Out, class Parse>
ReadResult read_file_with(const std::string& path, Out& out, Parse parse) {
  std::vector<std::uint8_t> bytes;
  ReadResult r = read_file_bytes(path, bytes);
  if (!r.ok) return r;
  r = parse(bytes.data(), bytes.size(), out);
  if (!r.ok) r.error = detail::one_line("'" + path + "': " + r.error);
  return r;
}

}  // namespace detail

}  // namespace asee::io
