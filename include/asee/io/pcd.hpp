// SPDX-License-Identifier: MIT
// PCL's PCD reader (v0.7; v0.5/0.6 headers tolerated: COLUMNS, missing SIZE/TYPE/COUNT/WIDTH/HEIGHT)
// for xyz [m]: DATA ascii, binary and binary_compressed (LZF, fields stored as contiguous arrays).
// x, y, z must be TYPE F of SIZE 4 or 8 and COUNT 1; every other field is skipped by SIZE * COUNT.
// Organized when HEIGHT > 1. Bounded: declared sizes must fit the bytes present. A cloud with no
// points comes back as width 0, height 1.
#pragma once

#include "asee/io/detail/lzf.hpp"
#include "asee/io/detail/parse_util.hpp"
#include "asee/io/file_bytes.hpp"
#include "asee/io/read_result.hpp"

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace asee::io {

namespace detail {

struct PcdField {
  std::string name;
  char type = 'F';
  std::size_t size = 4;
  std::size_t count = 1;
  std::size_t offset = 0;       ///< byte offset in a point record
  std::size_t value_index = 0;  ///< index of its first value on an ascii line
};

enum class PcdData { kAscii, kBinary, kBinaryCompressed };

struct PcdHeader {
  std::vector<PcdField> fields;
  std::size_t width = 0, height = 0, points = 0;
  bool has_width = false, has_height = false, has_points = false;
  PcdData data = PcdData::kAscii;
  std::size_t body = 0;        ///< offset of the first data byte
  std::size_t point_size = 0;  ///< bytes per point record
  std::size_t values = 0;      ///< values per ascii line
  int xyz[3] = {-1, -1, -1};   ///< field index of x, y, z
};

inline ReadResult pcd_fail(const std::string& msg) { return ReadResult::failure("pcd: " + msg); }

inline ReadResult parse_pcd_header(const std::uint8_t* data, std::size_t size, PcdHeader& h) {
  const std::string_view all(reinterpret_cast<const char*>(data), size);
  std::vector<std::string_view> tok;
  bool has_fields = false, has_size = false, has_type = false, has_count = false, has_data = false;
  std::vector<std::string> size_s, type_s, count_s;
  std::size_t pos = 0;
  std::size_t line_no = 0;
  while (pos < size && !has_data) {
    std::size_t nl = all.find('\n', pos);
    const bool last = nl == std::string_view::npos;
    if (last) nl = size;
    const std::string_view line = all.substr(pos, nl - pos);
    pos = last ? size : nl + 1;
    ++line_no;
    split_ws(line, tok);
    if (tok.empty() || tok[0].front() == '#') continue;
    const std::string_view key = tok[0];
    const std::size_t nargs = tok.size() - 1;
    auto one_count = [&](std::size_t& v, bool& seen) -> ReadResult {
      std::uint64_t x = 0;
      if (seen) return pcd_fail("repeated " + std::string(key));
      if (nargs != 1 || !parse_u64(tok[1], x))
        return pcd_fail(std::string(key) + " must be one non-negative integer, got " +
                        quote(nargs ? tok[1] : std::string_view()));
      if (x > 0xffffffffu) return pcd_fail(std::string(key) + " " + std::to_string(x) + " is implausibly large");
      v = static_cast<std::size_t>(x);
      seen = true;
      return ReadResult::success();
    };
    if (key == "VERSION") {
      continue;
    } else if (key == "FIELDS" || key == "COLUMNS") {
      if (has_fields) return pcd_fail("repeated FIELDS");
      if (nargs == 0) return pcd_fail("FIELDS is empty");
      has_fields = true;
      h.fields.resize(nargs);
      for (std::size_t i = 0; i < nargs; ++i) h.fields[i].name = std::string(tok[i + 1]);
    } else if (key == "SIZE" || key == "TYPE" || key == "COUNT") {
      bool& seen = key == "SIZE" ? has_size : key == "TYPE" ? has_type : has_count;
      std::vector<std::string>& dst = key == "SIZE" ? size_s : key == "TYPE" ? type_s : count_s;
      if (seen) return pcd_fail("repeated " + std::string(key));
      seen = true;
      dst.assign(tok.begin() + 1, tok.end());
    } else if (key == "WIDTH") {
      if (ReadResult r = one_count(h.width, h.has_width); !r.ok) return r;
    } else if (key == "HEIGHT") {
      if (ReadResult r = one_count(h.height, h.has_height); !r.ok) return r;
    } else if (key == "POINTS") {
      if (ReadResult r = one_count(h.points, h.has_points); !r.ok) return r;
    } else if (key == "VIEWPOINT") {
      continue;  // sensor pose; not needed for xyz
    } else if (key == "DATA") {
      if (nargs != 1) return pcd_fail("DATA needs one of ascii, binary, binary_compressed");
      if (tok[1] == "ascii") h.data = PcdData::kAscii;
      else if (tok[1] == "binary") h.data = PcdData::kBinary;
      else if (tok[1] == "binary_compressed") h.data = PcdData::kBinaryCompressed;
      else return pcd_fail("unknown DATA kind " + quote(tok[1]));
      has_data = true;
      h.body = pos;
    } else {
      return pcd_fail("unknown header line " + std::to_string(line_no) + " starting " + quote(key));
    }
  }
  if (!has_data) return pcd_fail("no DATA line in the header");
  if (!has_fields) return pcd_fail("no FIELDS line in the header");
  const std::size_t nf = h.fields.size();
  auto check_len = [&](const std::vector<std::string>& v, bool seen, const char* what) -> ReadResult {
    if (seen && v.size() != nf)
      return pcd_fail(std::string(what) + " has " + std::to_string(v.size()) + " entries for " +
                      std::to_string(nf) + " fields");
    return ReadResult::success();
  };
  if (ReadResult r = check_len(size_s, has_size, "SIZE"); !r.ok) return r;
  if (ReadResult r = check_len(type_s, has_type, "TYPE"); !r.ok) return r;
  if (ReadResult r = check_len(count_s, has_count, "COUNT"); !r.ok) return r;
  std::size_t offset = 0, values = 0;
  for (std::size_t i = 0; i < nf; ++i) {
    PcdField& f = h.fields[i];
    std::uint64_t v = 0;
    if (has_size) {
      if (!parse_u64(size_s[i], v) || (v != 1 && v != 2 && v != 4 && v != 8))
        return pcd_fail("SIZE of field " + quote(f.name) + " must be 1, 2, 4 or 8, got " + quote(size_s[i]));
      f.size = static_cast<std::size_t>(v);
    }
    if (has_type) {
      if (type_s[i].size() != 1 || (type_s[i][0] != 'F' && type_s[i][0] != 'I' && type_s[i][0] != 'U'))
        return pcd_fail("TYPE of field " + quote(f.name) + " must be F, I or U, got " + quote(type_s[i]));
      f.type = type_s[i][0];
    }
    if (f.type == 'F' && f.size != 4 && f.size != 8)
      return pcd_fail("field " + quote(f.name) + " is TYPE F of SIZE " + std::to_string(f.size));
    if (has_count) {
      if (!parse_u64(count_s[i], v) || v == 0 || v > 0xffffffffu)
        return pcd_fail("COUNT of field " + quote(f.name) + " must be a positive 32-bit integer, got " +
                        quote(count_s[i]));
      f.count = static_cast<std::size_t>(v);
    }
    f.offset = offset;
    f.value_index = values;
    std::size_t bytes = 0;
    if (!mul_ok(f.size, f.count, bytes) || !add_ok(offset, bytes, offset) || !add_ok(values, f.count, values))
      return pcd_fail("point record size overflows");
    for (int a = 0; a < 3; ++a) {
      if (f.name == std::string_view(&"xyz"[a], 1)) {
        if (h.xyz[a] >= 0) return pcd_fail("field " + quote(f.name) + " appears twice");
        if (f.type != 'F' || f.count != 1)
          return pcd_fail("field " + quote(f.name) + " must be TYPE F with COUNT 1");
        h.xyz[a] = static_cast<int>(i);
      }
    }
  }
  h.point_size = offset;
  h.values = values;
  for (int a = 0; a < 3; ++a)
    if (h.xyz[a] < 0) return pcd_fail(std::string("no '") + "xyz"[a] + "' field");
  // Older headers may give only POINTS, or only WIDTH.
  if (!h.has_height) h.height = 1;
  if (!h.has_width) {
    if (!h.has_points) return pcd_fail("header has neither WIDTH nor POINTS");
    if (h.height != 1 && h.points != 0) return pcd_fail("HEIGHT given without WIDTH");
    h.width = h.points;
  }
  std::size_t wh = 0;
  if (!mul_ok(h.width, h.height, wh)) return pcd_fail("WIDTH x HEIGHT overflows");
  if (!h.has_points) h.points = wh;
  if (wh != h.points)
    return pcd_fail("WIDTH x HEIGHT = " + std::to_string(h.width) + " x " + std::to_string(h.height) +
                    " does not match POINTS " + std::to_string(h.points));
  return ReadResult::success();
}

inline float load_float_field(const std::uint8_t* p, std::size_t field_size) {
  return field_size == 4 ? load<float>(p) : to_float(load<double>(p));
}

inline ReadResult read_pcd_ascii(const std::uint8_t* data, std::size_t size, const PcdHeader& h, CloudData& out) {
  const std::string_view all(reinterpret_cast<const char*>(data), size);
  const std::size_t remaining = size - h.body;
  // A line of V values has at least 2V - 1 bytes: cap the reservation by the bytes present.
  out.points.reserve(std::min(h.points, remaining / (2 * h.values - 1) + 1));
  std::vector<std::string_view> tok;
  std::size_t pos = h.body, line_no = 0;
  while (out.points.size() < h.points && pos < size) {
    std::size_t nl = all.find('\n', pos);
    if (nl == std::string_view::npos) nl = size;
    const std::string_view line = all.substr(pos, nl - pos);
    pos = nl + 1;
    ++line_no;
    split_ws(line, tok);
    if (tok.empty()) continue;
    if (tok.size() != h.values)
      return pcd_fail("ascii data line " + std::to_string(line_no) + " has " + std::to_string(tok.size()) +
                      " values, expected " + std::to_string(h.values));
    Eigen::Vector3f q;
    for (int a = 0; a < 3; ++a) {
      const std::string_view t = tok[h.fields[static_cast<std::size_t>(h.xyz[a])].value_index];
      double v = 0;
      if (!parse_double(t, v))
        return pcd_fail("ascii data line " + std::to_string(line_no) + ": " + quote(t) + " is not a number");
      q[a] = to_float(v);
    }
    out.points.push_back(q);
  }
  if (out.points.size() != h.points)
    return pcd_fail("ascii data has " + std::to_string(out.points.size()) + " points, header says " +
                    std::to_string(h.points));
  return ReadResult::success();
}

inline ReadResult read_pcd_binary(const std::uint8_t* body, std::size_t avail, const PcdHeader& h, CloudData& out) {
  std::size_t need = 0;
  if (!mul_ok(h.points, h.point_size, need) || need > avail)
    return pcd_fail("binary data truncated: " + std::to_string(h.points) + " points of " +
                    std::to_string(h.point_size) + " bytes, " + std::to_string(avail) + " bytes present");
  out.points.resize(h.points);
  const PcdField& fx = h.fields[static_cast<std::size_t>(h.xyz[0])];
  const PcdField& fy = h.fields[static_cast<std::size_t>(h.xyz[1])];
  const PcdField& fz = h.fields[static_cast<std::size_t>(h.xyz[2])];
  for (std::size_t i = 0; i < h.points; ++i) {
    const std::uint8_t* rec = body + i * h.point_size;
    out.points[i] = Eigen::Vector3f(load_float_field(rec + fx.offset, fx.size), load_float_field(rec + fy.offset, fy.size),
                                    load_float_field(rec + fz.offset, fz.size));
  }
  return ReadResult::success();
}

inline ReadResult read_pcd_compressed(const std::uint8_t* body, std::size_t avail, const PcdHeader& h,
                                      CloudData& out) {
  if (avail < 8) return pcd_fail("binary_compressed data truncated: no size words");
  const std::size_t comp = load<std::uint32_t>(body);
  const std::size_t raw = load<std::uint32_t>(body + 4);
  if (comp > avail - 8)
    return pcd_fail("binary_compressed data truncated: " + std::to_string(comp) + " compressed bytes declared, " +
                    std::to_string(avail - 8) + " present");
  std::size_t need = 0;
  if (!mul_ok(h.points, h.point_size, need) || need != raw)
    return pcd_fail("binary_compressed uncompressed size " + std::to_string(raw) + " does not match " +
                    std::to_string(h.points) + " points of " + std::to_string(h.point_size) + " bytes");
  if (raw > comp * kLzfMaxRatio)
    return pcd_fail("binary_compressed uncompressed size " + std::to_string(raw) + " is impossible for " +
                    std::to_string(comp) + " compressed bytes");
  std::vector<std::uint8_t> buf(raw);
  if (raw > 0 && !lzf_decompress(body + 8, comp, buf.data(), raw))
    return pcd_fail("binary_compressed LZF data is corrupt");
  // After decompression each field is one contiguous array: field f starts at offset_f * points.
  out.points.resize(h.points);
  const std::uint8_t* arr[3];
  std::size_t sz[3];
  for (int a = 0; a < 3; ++a) {
    const PcdField& f = h.fields[static_cast<std::size_t>(h.xyz[a])];
    arr[a] = buf.data() + f.offset * h.points;
    sz[a] = f.size;
  }
  for (std::size_t i = 0; i < h.points; ++i)
    out.points[i] = Eigen::Vector3f(load_float_field(arr[0] + i * sz[0], sz[0]), load_float_field(arr[1] + i * sz[1], sz[1]),
                                    load_float_field(arr[2] + i * sz[2], sz[2]));
  return ReadResult::success();
}

inline ReadResult read_pcd_impl(const std::uint8_t* data, std::size_t size, CloudData& out) {
  out.clear();
  if (data == nullptr || size == 0) return pcd_fail("empty input");
  PcdHeader h;
  if (ReadResult r = parse_pcd_header(data, size, h); !r.ok) return r;
  const std::uint8_t* body = data + h.body;
  const std::size_t avail = size - h.body;
  ReadResult r = h.data == PcdData::kAscii    ? read_pcd_ascii(data, size, h, out)
                 : h.data == PcdData::kBinary ? read_pcd_binary(body, avail, h, out)
                                              : read_pcd_compressed(body, avail, h, out);
  if (!r.ok) {
    out.clear();
    return r;
  }
  set_layout(out, h.width, h.height);
  return r;
}

}  // namespace detail

/// Parse a PCD file held in memory (`size` bytes at `data`) into `out`. Never throws.
inline ReadResult read_pcd(const std::uint8_t* data, std::size_t size, CloudData& out) {
  return detail::guarded("pcd", [&] { return detail::read_pcd_impl(data, size, out); });
}

/// Read and parse the PCD file at `path`.
inline ReadResult read_pcd_file(const std::string& path, CloudData& out) {
  out.clear();
  return detail::read_file_with(path, out, read_pcd);
}

}  // namespace asee::io
