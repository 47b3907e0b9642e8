// SPDX-License-Identifier: MIT
// NumPy .npy reader (format versions 1.0, 2.0, 3.0) for xyz clouds [m]: dtype '<f4' or '<f8',
// shape (N, 3) -> unorganized N points, shape (H, W, 3) -> organized W x H (row v = first index).
// C and Fortran order are both supported. Bounded: the declared shape must fit the bytes present.
// A shape with no points, e.g. (0, 3) or (H, 0, 3), gives an empty cloud: width 0, height 1.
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

/// The three keys of a .npy header dict, as parsed.
struct NpyHeader {
  std::string descr;
  bool fortran_order = false;
  std::vector<std::uint64_t> shape;
  bool has_descr = false, has_fortran = false, has_shape = false;
};

/// Parser of the Python-literal dict in a .npy header: {'descr': '<f4', 'fortran_order': False,
/// 'shape': (3, 3), }. Accepts single- or double-quoted strings, True/False, tuples of integers.
class NpyDictParser {
 public:
  explicit NpyDictParser(std::string_view s) : s_(s) {}

  bool parse(NpyHeader& h, std::string& err) {
    skip_ws();
    if (!eat('{')) return fail(err, "header is not a dict");
    for (;;) {
      skip_ws();
      if (eat('}')) break;
      std::string key;
      if (!parse_string(key)) return fail(err, "bad key in header dict");
      skip_ws();
      if (!eat(':')) return fail(err, "expected ':' after key " + quote(key));
      skip_ws();
      if (key == "descr") {
        if (peek() == '[') return fail(err, "structured dtype is not supported (need '<f4' or '<f8')");
        if (h.has_descr || !parse_string(h.descr)) return fail(err, "bad or repeated 'descr'");
        h.has_descr = true;
      } else if (key == "fortran_order") {
        if (h.has_fortran || !parse_bool(h.fortran_order)) return fail(err, "bad or repeated 'fortran_order'");
        h.has_fortran = true;
      } else if (key == "shape") {
        if (h.has_shape || !parse_tuple(h.shape)) return fail(err, "bad or repeated 'shape'");
        h.has_shape = true;
      } else {
        return fail(err, "unexpected key " + quote(key) + " in header");
      }
      skip_ws();
      if (eat(',')) continue;
      skip_ws();
      if (eat('}')) break;
      return fail(err, "expected ',' or '}' in header dict");
    }
    if (!h.has_descr || !h.has_fortran || !h.has_shape)
      return fail(err, "header lacks 'descr', 'fortran_order' or 'shape'");
    return true;
  }

 private:
  static bool fail(std::string& err, std::string msg) {
    err = std::move(msg);
    return false;
  }
  char peek() const { return i_ < s_.size() ? s_[i_] : '\0'; }
  bool eat(char c) {
    if (i_ < s_.size() && s_[i_] == c) {
      ++i_;
      return true;
    }
    return false;
  }
  void skip_ws() {
    while (i_ < s_.size() && is_space(s_[i_])) ++i_;
  }
  bool parse_string(std::string& out) {
    const char q = peek();
    if (q != '\'' && q != '"') return false;
    ++i_;
    out.clear();
    while (i_ < s_.size() && s_[i_] != q) {
      if (s_[i_] == '\\' || out.size() > 64) return false;  // no escapes in the keys and values we accept
      out += s_[i_++];
    }
    return eat(q);
  }
  bool parse_bool(bool& b) {
    if (s_.substr(i_, 4) == "True") {
      b = true;
      i_ += 4;
      return true;
    }
    if (s_.substr(i_, 5) == "False") {
      b = false;
      i_ += 5;
      return true;
    }
    return false;
  }
  bool parse_tuple(std::vector<std::uint64_t>& dims) {
    constexpr std::size_t kMaxDims = 32;
    if (!eat('(')) return false;
    dims.clear();
    for (;;) {
      skip_ws();
      if (eat(')')) return true;
      const std::size_t start = i_;
      while (i_ < s_.size() && s_[i_] >= '0' && s_[i_] <= '9') ++i_;
      std::uint64_t d = 0;
      if (!parse_u64(s_.substr(start, i_ - start), d)) return false;
      eat('L');  // Python 2 long suffix
      if (dims.size() >= kMaxDims) return false;
      dims.push_back(d);
      skip_ws();
      if (eat(',')) continue;
      skip_ws();
      if (eat(')')) return true;
      return false;
    }
  }

  std::string_view s_;
  std::size_t i_ = 0;
};

inline std::string shape_string(const std::vector<std::uint64_t>& shape) {
  std::string s = "(";
  for (std::size_t i = 0; i < shape.size(); ++i) {
    if (i) s += ", ";
    s += std::to_string(shape[i]);
  }
  if (shape.size() == 1) s += ",";
  return s + ")";
}

inline ReadResult read_npy_impl(const std::uint8_t* data, std::size_t size, CloudData& out) {
  out.clear();
  static const std::uint8_t kMagic[6] = {0x93, 'N', 'U', 'M', 'P', 'Y'};
  if (data == nullptr || size < 10 || std::memcmp(data, kMagic, 6) != 0)
    return ReadResult::failure("npy: not a .npy file (bad magic)");
  const unsigned major = data[6];
  std::size_t header_len = 0, header_start = 0;
  if (major == 1) {
    header_len = load<std::uint16_t>(data + 8);
    header_start = 10;
  } else if (major == 2 || major == 3) {
    if (size < 12) return ReadResult::failure("npy: truncated header");
    header_len = load<std::uint32_t>(data + 8);
    header_start = 12;
  } else {
    return ReadResult::failure("npy: unsupported format version " + std::to_string(major) + "." +
                               std::to_string(data[7]));
  }
  if (header_len > size - header_start)
    return ReadResult::failure("npy: header length " + std::to_string(header_len) + " exceeds the " +
                               std::to_string(size - header_start) + " bytes present");
  const std::string_view text(reinterpret_cast<const char*>(data + header_start), header_len);
  NpyHeader h;
  std::string err;
  if (!NpyDictParser(text).parse(h, err)) return ReadResult::failure("npy: " + err);

  std::size_t item = 0;
  if (h.descr == "<f4" || h.descr == "f4") {
    item = 4;
  } else if (h.descr == "<f8" || h.descr == "f8") {
    item = 8;
  } else if (h.descr == ">f4" || h.descr == ">f8") {
    return ReadResult::failure("npy: big-endian dtype " + quote(h.descr) + " is not supported");
  } else {
    return ReadResult::failure("npy: dtype " + quote(h.descr) + " is not supported (need '<f4' or '<f8')");
  }

  const auto& sh = h.shape;
  const bool flat = sh.size() == 2 && sh[1] == 3;
  const bool grid = sh.size() == 3 && sh[2] == 3;
  if (!flat && !grid)
    return ReadResult::failure("npy: shape " + shape_string(sh) + " is not N x 3 or H x W x 3");
  const std::size_t body = size - header_start - header_len;
  // Checked products: a hostile shape cannot overflow or allocate more than the bytes present.
  const std::uint64_t H64 = grid ? sh[0] : 1, W64 = grid ? sh[1] : sh[0];
  constexpr std::uint64_t kMaxDim = std::numeric_limits<std::size_t>::max();
  const std::size_t H = static_cast<std::size_t>(H64 > kMaxDim ? kMaxDim : H64);
  const std::size_t W = static_cast<std::size_t>(W64 > kMaxDim ? kMaxDim : W64);
  std::size_t n = 0, need = 0;
  if (!mul_ok(H, W, n) || !mul_ok(n, 3 * item, need) || need > body)
    return ReadResult::failure("npy: data truncated: shape " + shape_string(sh) + " needs " +
                               (mul_ok(n, 3 * item, need) ? std::to_string(need) : std::string("too many")) +
                               " bytes, " + std::to_string(body) + " present");

  if (n == 0) {  // (0, 3), or a grid with an empty dimension: no rows to walk
    set_layout(out, W, H);
    return ReadResult::success();
  }
  const std::uint8_t* p = data + header_start + header_len;
  out.points.resize(n);
  // Element (point i, component c): C order i*3 + c; Fortran order i' + n*c, where for the grid
  // case i' = h + H*w (first index fastest) while the output index is h*W + w.
  for (std::size_t v = 0; v < H; ++v) {
    for (std::size_t u = 0; u < W; ++u) {
      Eigen::Vector3f q;
      for (int c = 0; c < 3; ++c) {
        const std::size_t e = h.fortran_order ? (v + H * u) + n * static_cast<std::size_t>(c)
                                              : (v * W + u) * 3 + static_cast<std::size_t>(c);
        q[c] = item == 4 ? load<float>(p + e * 4) : to_float(load<double>(p + e * 8));
      }
      out.points[v * W + u] = q;
    }
  }
  set_layout(out, W, H);
  return ReadResult::success();
}

}  // namespace detail

/// Parse a .npy file held in memory (`size` bytes at `data`) into `out`. Never throws.
inline ReadResult read_npy(const std::uint8_t* data, std::size_t size, CloudData& out) {
  return detail::guarded("npy", [&] { return detail::read_npy_impl(data, size, out); });
}

/// Read and parse the .npy file at `path`.
inline ReadResult read_npy_file(const std::string& path, CloudData& out) {
  out.clear();
  return detail::read_file_with(path, out, read_npy);
}

}  // namespace asee::io
