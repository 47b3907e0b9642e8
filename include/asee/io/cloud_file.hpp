// SPDX-License-Identifier: MIT
// read_cloud_file: read a .pcd, .ply or .npy point cloud [m], chosen by the file's extension
// (case-insensitive). One-line errors for unknown extensions, missing and empty files.
#pragma once

#include "asee/io/file_bytes.hpp"
#include "asee/io/npy.hpp"
#include "asee/io/pcd.hpp"
#include "asee/io/ply.hpp"
#include "asee/io/read_result.hpp"

#include <string>

namespace asee::io {

/// The lower-case extension of `path` including the dot (".pcd"), or "" when there is none.
inline std::string lower_extension(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  const std::size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return {};
  std::string ext = path.substr(dot);
  for (char& c : ext)
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  return ext;
}

/// Read the cloud at `path` into `out`; the format is chosen by the extension (.pcd, .ply, .npy).
inline ReadResult read_cloud_file(const std::string& path, CloudData& out) {
  out.clear();
  const std::string ext = lower_extension(path);
  ReadResult (*parse)(const std::uint8_t*, std::size_t, CloudData&) = nullptr;
  if (ext == ".pcd") parse = read_pcd;
  else if (ext == ".ply") parse = read_ply;
  else if (ext == ".npy") parse = read_npy;
  else
    return ReadResult::failure("cloud_file: unknown extension " + detail::quote(ext) + " of '" + path +
                               "' (expected .pcd, .ply or .npy)");
  std::vector<std::uint8_t> bytes;
  ReadResult r = read_file_bytes(path, bytes);
  if (!r.ok) return ReadResult::failure("cloud_file: " + r.error);
  if (bytes.empty()) return ReadResult::failure("cloud_file: '" + path + "' is empty");
  r = parse(bytes.data(), bytes.size(), out);
  if (!r.ok) return ReadResult::failure("'" + path + "': " + r.error);
  return r;
}

}  // namespace asee::io
