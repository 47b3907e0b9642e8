// SPDX-License-Identifier: MIT
// PLY reader for xyz [m]: format ascii, binary_little_endian and binary_big_endian 1.0.
// Reads `element vertex N` (x, y, z of any scalar type, cast to float); elements declared before
// the vertices are skipped record by record, those after them are ignored. List properties are
// skipped using their count. Bounded: every count is checked against the bytes present.
#pragma once

#include "asee/io/detail/parse_util.hpp"
#include "asee/io/file_bytes.hpp"
#include "asee/io/read_result.hpp"

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace asee::io {

namespace detail {

enum class PlyType : std::uint8_t { kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64 };

inline bool ply_type(std::string_view s, PlyType& t) {
  struct Name {
    const char* a;
    const char* b;
    PlyType t;
  };
  static const Name kNames[] = {{"char", "int8", PlyType::kInt8},       {"uchar", "uint8", PlyType::kUint8},
                                {"short", "int16", PlyType::kInt16},    {"ushort", "uint16", PlyType::kUint16},
                                {"int", "int32", PlyType::kInt32},      {"uint", "uint32", PlyType::kUint32},
                                {"float", "float32", PlyType::kFloat32}, {"double", "float64", PlyType::kFloat64}};
  for (const Name& n : kNames)
    if (s == n.a || s == n.b) {
      t = n.t;
      return true;
    }
  return false;
}

constexpr std::size_t ply_size(PlyType t) {
  switch (t) {
    case PlyType::kInt8: case PlyType::kUint8: return 1;
    case PlyType::kInt16: case PlyType::kUint16: return 2;
    case PlyType::kInt32: case PlyType::kUint32: case PlyType::kFloat32: return 4;
    case PlyType::kFloat64: return 8;
  }
  return 1;
}

constexpr bool ply_is_integer(PlyType t) { return t != PlyType::kFloat32 && t != PlyType::kFloat64; }

inline double ply_load(const std::uint8_t* p, PlyType t, bool big) {
  switch (t) {
    case PlyType::kInt8: return static_cast<std::int8_t>(p[0]);
    case PlyType::kUint8: return p[0];
    case PlyType::kInt16: return load<std::int16_t>(p, big);
    case PlyType::kUint16: return load<std::uint16_t>(p, big);
    case PlyType::kInt32: return load<std::int32_t>(p, big);
    case PlyType::kUint32: return load<std::uint32_t>(p, big);
    case PlyType::kFloat32: return load<float>(p, big);
    case PlyType::kFloat64: return load<double>(p, big);
  }
  return 0.0;
}

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::kFloat32;
  bool is_list = false;
  PlyType count_type = PlyType::kUint8;
};

struct PlyElement {
  std::string name;
  std::size_t count = 0;
  std::vector<PlyProperty> props;
};

enum class PlyFormat { kAscii, kBinaryLe, kBinaryBe };

inline ReadResult ply_fail(const std::string& msg) { return ReadResult::failure("ply: " + msg); }

/// Reads the body: a byte cursor for binary, a token cursor for ascii.
class PlyBody {
 public:
  PlyBody(const std::uint8_t* data, std::size_t size, std::size_t pos, PlyFormat f)
      : d_(data), n_(size), i_(pos), fmt_(f) {}

  std::size_t remaining() const { return n_ - i_; }

  /// Next scalar of type t as a double; false at end of data or on a malformed token.
  bool scalar(PlyType t, double& v) {
    if (fmt_ == PlyFormat::kAscii) {
      std::string_view tok;
      if (!token(tok)) return false;
      if (ply_is_integer(t)) {
        std::int64_t k = 0;
        if (!parse_i64(tok, k)) return false;
        v = static_cast<double>(k);
        return true;
      }
      return parse_double(tok, v);
    }
    const std::size_t s = ply_size(t);
    if (s > remaining()) return false;
    v = ply_load(d_ + i_, t, fmt_ == PlyFormat::kBinaryBe);
    i_ += s;
    return true;
  }

  /// Skip one scalar of type t.
  bool skip(PlyType t) {
    if (fmt_ == PlyFormat::kAscii) {
      std::string_view tok;
      return token(tok);
    }
    const std::size_t s = ply_size(t);
    if (s > remaining()) return false;
    i_ += s;
    return true;
  }

  /// Skip the items of a list property whose count has been read. Each item consumes input, so a
  /// hostile count ends at the end of the data.
  bool skip_items(std::uint64_t k, PlyType t) {
    if (fmt_ != PlyFormat::kAscii) {
      std::size_t bytes = 0;
      if (k > remaining() || !mul_ok(static_cast<std::size_t>(k), ply_size(t), bytes) || bytes > remaining())
        return false;
      i_ += bytes;
      return true;
    }
    for (std::uint64_t j = 0; j < k; ++j)
      if (!skip(t)) return false;
    return true;
  }

 private:
  bool token(std::string_view& tok) {
    while (i_ < n_ && is_space(static_cast<char>(d_[i_]))) ++i_;
    const std::size_t start = i_;
    while (i_ < n_ && !is_space(static_cast<char>(d_[i_]))) ++i_;
    if (i_ == start) return false;
    tok = std::string_view(reinterpret_cast<const char*>(d_ + start), i_ - start);
    return true;
  }

  const std::uint8_t* d_;
  std::size_t n_;
  std::size_t i_;
  PlyFormat fmt_;
};

/// One record of element e: x, y, z go to xyz (when idx >= 0), lists are skipped.
inline bool ply_record(PlyBody& b, const PlyElement& e, const int idx[3], Eigen::Vector3f* xyz) {
  for (std::size_t p = 0; p < e.props.size(); ++p) {
    const PlyProperty& pr = e.props[p];
    if (pr.is_list) {
      double c = 0;
      if (!b.scalar(pr.count_type, c) || !(c >= 0) || c > 4294967295.0) return false;
      if (!b.skip_items(static_cast<std::uint64_t>(c), pr.type)) return false;
      continue;
    }
    int axis = -1;
    if (xyz != nullptr)
      for (int a = 0; a < 3; ++a)
        if (idx[a] == static_cast<int>(p)) axis = a;
    if (axis < 0) {
      if (!b.skip(pr.type)) return false;
      continue;
    }
    double v = 0;
    if (!b.scalar(pr.type, v)) return false;
    (*xyz)[axis] = to_float(v);
  }
  return true;
}

inline ReadResult read_ply_impl(const std::uint8_t* data, std::size_t size, CloudData& out) {
  out.clear();
  if (data == nullptr || size == 0) return ply_fail("empty input");
  const std::string_view all(reinterpret_cast<const char*>(data), size);
  std::vector<std::string_view> tok;
  std::vector<PlyElement> elements;
  PlyFormat fmt = PlyFormat::kAscii;
  bool has_format = false, ended = false;
  std::size_t pos = 0, line_no = 0;
  while (pos < size && !ended) {
    std::size_t nl = all.find('\n', pos);
    const bool last = nl == std::string_view::npos;
    if (last) nl = size;
    const std::string_view line = all.substr(pos, nl - pos);
    pos = last ? size : nl + 1;
    ++line_no;
    split_ws(line, tok);
    if (line_no == 1) {
      if (tok.size() != 1 || tok[0] != "ply") return ply_fail("not a PLY file (first line is not 'ply')");
      continue;
    }
    if (tok.empty()) continue;
    const std::string_view key = tok[0];
    const std::string where = " (header line " + std::to_string(line_no) + ")";
    if (key == "comment" || key == "obj_info") continue;
    if (key == "format") {
      if (has_format || tok.size() != 3) return ply_fail("bad format line" + where);
      if (tok[1] == "ascii") fmt = PlyFormat::kAscii;
      else if (tok[1] == "binary_little_endian") fmt = PlyFormat::kBinaryLe;
      else if (tok[1] == "binary_big_endian") fmt = PlyFormat::kBinaryBe;
      else return ply_fail("unknown format " + quote(tok[1]));
      if (tok[2] != "1.0") return ply_fail("unsupported format version " + quote(tok[2]));
      has_format = true;
    } else if (key == "element") {
      std::uint64_t n = 0;
      if (tok.size() != 3 || !parse_u64(tok[2], n) || n > 0xffffffffu)
        return ply_fail("element needs a name and a non-negative 32-bit count" + where);
      elements.push_back(PlyElement{std::string(tok[1]), static_cast<std::size_t>(n), {}});
    } else if (key == "property") {
      if (elements.empty()) return ply_fail("property before any element" + where);
      PlyProperty pr;
      if (tok.size() == 5 && tok[1] == "list") {
        pr.is_list = true;
        if (!ply_type(tok[2], pr.count_type) || !ply_is_integer(pr.count_type) || !ply_type(tok[3], pr.type))
          return ply_fail("bad list property types" + where);
        pr.name = std::string(tok[4]);
      } else if (tok.size() == 3) {
        if (!ply_type(tok[1], pr.type)) return ply_fail("unknown property type " + quote(tok[1]) + where);
        pr.name = std::string(tok[2]);
      } else {
        return ply_fail("bad property line" + where);
      }
      elements.back().props.push_back(pr);
    } else if (key == "end_header") {
      ended = true;
    } else {
      return ply_fail("unknown header keyword " + quote(key) + where);
    }
  }
  if (!ended) return ply_fail("no end_header");
  if (!has_format) return ply_fail("no format line");

  std::size_t vi = elements.size();
  for (std::size_t i = 0; i < elements.size(); ++i)
    if (elements[i].name == "vertex") {
      vi = i;
      break;
    }
  if (vi == elements.size()) return ply_fail("no 'vertex' element");
  const PlyElement& ve = elements[vi];
  int idx[3] = {-1, -1, -1};
  for (std::size_t p = 0; p < ve.props.size(); ++p)
    for (int a = 0; a < 3; ++a)
      if (ve.props[p].name == std::string_view(&"xyz"[a], 1)) {
        if (idx[a] >= 0) return ply_fail(std::string("vertex property '") + "xyz"[a] + "' appears twice");
        if (ve.props[p].is_list) return ply_fail(std::string("vertex property '") + "xyz"[a] + "' is a list");
        idx[a] = static_cast<int>(p);
      }
  for (int a = 0; a < 3; ++a)
    if (idx[a] < 0) return ply_fail(std::string("vertex element has no '") + "xyz"[a] + "' property");

  PlyBody body(data, size, pos, fmt);
  for (std::size_t i = 0; i < vi; ++i) {  // elements before the vertices: skip their records
    const PlyElement& e = elements[i];
    if (e.props.empty()) continue;  // records of no properties occupy no bytes
    for (std::size_t r = 0; r < e.count; ++r)
      if (!ply_record(body, e, idx, nullptr))
        return ply_fail("data truncated or malformed in element " + quote(e.name) + " record " + std::to_string(r));
  }
  // Each vertex record occupies at least one byte (binary) or two (ascii): cap the reservation.
  out.points.reserve(std::min(ve.count, body.remaining() + 1));
  for (std::size_t r = 0; r < ve.count; ++r) {
    Eigen::Vector3f q;
    if (!ply_record(body, ve, idx, &q)) {
      out.clear();
      return ply_fail("vertex data truncated or malformed at vertex " + std::to_string(r) + " of " +
                      std::to_string(ve.count));
    }
    out.points.push_back(q);
  }
  set_layout(out, out.points.size(), 1);
  return ReadResult::success();
}

}  // namespace detail

/// Parse a PLY file held in memory (`size` bytes at `data`) into `out` (unorganized). Never throws.
inline ReadResult read_ply(const std::uint8_t* data, std::size_t size, CloudData& out) {
  return detail::guarded("ply", [&] { return detail::read_ply_impl(data, size, out); });
}

/// Read and parse the PLY file at `path`.
inline ReadResult read_ply_file(const std::string& path, CloudData& out) {
  out.clear();
  return detail::read_file_with(path, out, read_ply);
}

}  // namespace asee::io
