// SPDX-License-Identifier: MIT
// Test-only writers for the io readers: .npy, PCD (ascii, binary, binary_compressed with a small
// LZF compressor), PLY (ascii, binary LE/BE), plus checks shared by the io tests.
#pragma once

#include <asee/io/read_result.hpp>

#include <Eigen/Core>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <vector>

namespace asee::io::test {

using Bytes = std::vector<std::uint8_t>;

inline void append(Bytes& b, const std::string& s) { b.insert(b.end(), s.begin(), s.end()); }
template <class T>
void append_le(Bytes& b, T v) {
  std::uint8_t t[sizeof(T)];
  std::memcpy(t, &v, sizeof(T));
  b.insert(b.end(), t, t + sizeof(T));
}
template <class T>
void append_be(Bytes& b, T v) {
  std::uint8_t t[sizeof(T)];
  std::memcpy(t, &v, sizeof(T));
  for (std::size_t i = 0; i < sizeof(T); ++i) b.push_back(t[sizeof(T) - 1 - i]);
}
inline Bytes bytes(const std::string& s) { return Bytes(s.begin(), s.end()); }

/// Seeded random points in a D405-like box [m].
inline std::vector<Eigen::Vector3f> random_points(std::size_t n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> xy(-0.2f, 0.2f), z(0.07f, 0.37f);
  std::vector<Eigen::Vector3f> p(n);
  for (auto& q : p) q = Eigen::Vector3f(xy(rng), xy(rng), z(rng));
  return p;
}

/// Same points, NaN treated as equal to NaN.
inline bool same_points(const std::vector<Eigen::Vector3f>& a, const std::vector<Eigen::Vector3f>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    for (int c = 0; c < 3; ++c) {
      const float x = a[i][c], y = b[i][c];
      if (std::isnan(x) != std::isnan(y) || (!std::isnan(x) && x != y)) return false;
    }
  return true;
}

/// A failure must carry a non-empty one-line message.
inline void expect_one_line_error(const ReadResult& r, const std::string& what) {
  EXPECT_FALSE(r.ok) << what;
  EXPECT_FALSE(r.error.empty()) << what;
  EXPECT_EQ(r.error.find('\n'), std::string::npos) << what << ": " << r.error;
  EXPECT_EQ(r.error.find('\r'), std::string::npos) << what << ": " << r.error;
}

// ---- .npy ----
/// A .npy file with the given header dict text and payload, padded as NumPy pads (to 64 bytes).
inline Bytes make_npy(const std::string& dict, const Bytes& payload, int major = 1) {
  const std::size_t prefix = major == 1 ? 10 : 12;
  std::string h = dict;
  while ((prefix + h.size() + 1) % 64 != 0) h += ' ';
  h += '\n';
  Bytes b = {0x93, 'N', 'U', 'M', 'P', 'Y', static_cast<std::uint8_t>(major), 0};
  if (major == 1) append_le<std::uint16_t>(b, static_cast<std::uint16_t>(h.size()));
  else append_le<std::uint32_t>(b, static_cast<std::uint32_t>(h.size()));
  append(b, h);
  b.insert(b.end(), payload.begin(), payload.end());
  return b;
}
inline std::string npy_dict(const std::string& descr, bool fortran, const std::string& shape) {
  return "{'descr': '" + descr + "', 'fortran_order': " + (fortran ? "True" : "False") + ", 'shape': " + shape +
         ", }";
}
/// Payload of points in C order as float (item 4) or double (item 8).
inline Bytes npy_payload(const std::vector<Eigen::Vector3f>& p, int item) {
  Bytes b;
  for (const auto& q : p)
    for (int c = 0; c < 3; ++c) {
      if (item == 4) append_le<float>(b, q[c]);
      else append_le<double>(b, static_cast<double>(q[c]));
    }
  return b;
}

// ---- LZF (test-only compressor: greedy, brute-force match search in the 8 KiB window) ----
inline Bytes lzf_compress(const Bytes& in) {
  Bytes out;
  std::size_t i = 0, lit_start = 0;
  auto flush_literals = [&](std::size_t end) {
    while (lit_start < end) {
      const std::size_t n = std::min<std::size_t>(32, end - lit_start);
      out.push_back(static_cast<std::uint8_t>(n - 1));
      out.insert(out.end(), in.begin() + static_cast<long>(lit_start), in.begin() + static_cast<long>(lit_start + n));
      lit_start += n;
    }
  };
  while (i < in.size()) {
    std::size_t best_len = 0, best_back = 0;
    const std::size_t max_len = std::min<std::size_t>(264, in.size() - i);
    const std::size_t lo = i > 8192 ? i - 8192 : 0;
    for (std::size_t j = i; j-- > lo;) {  // nearest first
      std::size_t l = 0;
      while (l < max_len && in[j + l] == in[i + l]) ++l;  // may overlap the current position
      if (l > best_len) {
        best_len = l;
        best_back = i - j;
        if (l == max_len) break;
      }
      if (i - j > 512 && best_len >= 3) break;  // keep the test fast
    }
    if (best_len < 3) {
      ++i;
      continue;
    }
    flush_literals(i);
    const std::size_t len = best_len - 2, off = best_back - 1;
    if (len < 7) {
      out.push_back(static_cast<std::uint8_t>((len << 5) | (off >> 8)));
    } else {
      out.push_back(static_cast<std::uint8_t>((7 << 5) | (off >> 8)));
      out.push_back(static_cast<std::uint8_t>(len - 7));
    }
    out.push_back(static_cast<std::uint8_t>(off & 0xff));
    i += best_len;
    lit_start = i;
  }
  flush_literals(in.size());
  return out;
}

// ---- PCD ----
enum class PcdKind { kAscii, kBinary, kCompressed };

/// An xyz (+ optional extra fields) PCD. Layout per point: x y z [rgb U4] [normal_x F4] [pad F8]
/// where the extras are toggled by `extras`. x, y, z are F4, or F8 when `doubles`.
inline Bytes make_pcd(const std::vector<Eigen::Vector3f>& p, std::size_t width, std::size_t height, PcdKind kind,
                      bool extras = false, bool doubles = false) {
  const std::string fs = doubles ? "8" : "4";
  std::string h = "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\n";
  h += std::string("FIELDS ") + (extras ? "rgb x y z normal_x curvature\n" : "x y z\n");
  h += "SIZE " + std::string(extras ? "4 " : "") + fs + " " + fs + " " + fs + (extras ? " 4 8" : "") + "\n";
  h += std::string("TYPE ") + (extras ? "U " : "") + "F F F" + (extras ? " F F" : "") + "\n";
  h += std::string("COUNT ") + (extras ? "1 " : "") + "1 1 1" + (extras ? " 3 1" : "") + "\n";
  h += "WIDTH " + std::to_string(width) + "\nHEIGHT " + std::to_string(height) + "\nVIEWPOINT 0 0 0 1 0 0 0\n";
  h += "POINTS " + std::to_string(p.size()) + "\n";
  h += std::string("DATA ") + (kind == PcdKind::kAscii ? "ascii" : kind == PcdKind::kBinary ? "binary" : "binary_compressed") + "\n";
  Bytes b = bytes(h);
  if (kind == PcdKind::kAscii) {
    char buf[64];
    for (std::size_t i = 0; i < p.size(); ++i) {
      std::string line;
      if (extras) line += std::to_string(4278190080u + i) + " ";
      for (int c = 0; c < 3; ++c) {
        if (std::isnan(p[i][c])) {
          line += "nan";
        } else {
          std::snprintf(buf, sizeof buf, "%.9g", static_cast<double>(p[i][c]));
          line += buf;
        }
        line += c < 2 ? " " : "";
      }
      if (extras) line += " 0.5 -0.25 1e-3 0.125";
      append(b, line + "\n");
    }
    return b;
  }
  auto put_xyz = [&](Bytes& o, float v) {
    if (doubles) append_le<double>(o, static_cast<double>(v));
    else append_le<float>(o, v);
  };
  Bytes raw;
  if (kind == PcdKind::kBinary) {
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (extras) append_le<std::uint32_t>(raw, static_cast<std::uint32_t>(0xff000000u + i));
      for (int c = 0; c < 3; ++c) put_xyz(raw, p[i][c]);
      if (extras) {
        for (float v : {0.5f, -0.25f, 1e-3f}) append_le<float>(raw, v);
        append_le<double>(raw, 0.125);
      }
    }
    b.insert(b.end(), raw.begin(), raw.end());
    return b;
  }
  // binary_compressed: each field's array contiguous, in FIELDS order.
  if (extras)
    for (std::size_t i = 0; i < p.size(); ++i) append_le<std::uint32_t>(raw, static_cast<std::uint32_t>(0xff000000u + i));
  for (int c = 0; c < 3; ++c)
    for (std::size_t i = 0; i < p.size(); ++i) put_xyz(raw, p[i][c]);
  if (extras) {
    for (std::size_t i = 0; i < p.size(); ++i)
      for (float v : {0.5f, -0.25f, 1e-3f}) append_le<float>(raw, v);
    for (std::size_t i = 0; i < p.size(); ++i) append_le<double>(raw, 0.125);
  }
  const Bytes comp = lzf_compress(raw);
  append_le<std::uint32_t>(b, static_cast<std::uint32_t>(comp.size()));
  append_le<std::uint32_t>(b, static_cast<std::uint32_t>(raw.size()));
  b.insert(b.end(), comp.begin(), comp.end());
  return b;
}

// ---- PLY ----
enum class PlyKind { kAscii, kBinaryLe, kBinaryBe };

/// A PLY with a leading 'camera' element (skipped), vertices (x y z float or double, plus uchar
/// colour and a list property when `extras`), then faces (ignored).
inline Bytes make_ply(const std::vector<Eigen::Vector3f>& p, PlyKind kind, bool extras = false, bool doubles = false) {
  const std::string t = doubles ? "double" : "float";
  std::string h = "ply\nformat ";
  h += kind == PlyKind::kAscii ? "ascii" : kind == PlyKind::kBinaryLe ? "binary_little_endian" : "binary_big_endian";
  h += " 1.0\ncomment made by asee tests\n";
  if (extras) h += "element camera 2\nproperty float view_px\nproperty list uchar int ids\n";
  h += "element vertex " + std::to_string(p.size()) + "\n";
  if (extras) h += "property uchar red\n";
  h += "property " + t + " x\nproperty " + t + " y\nproperty " + t + " z\n";
  if (extras) h += "property list uint8 float32 extra\nproperty short s\n";
  h += "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  Bytes b = bytes(h);
  const bool be = kind == PlyKind::kBinaryBe;
  auto put = [&](auto v) {
    if (be) append_be(b, v);
    else append_le(b, v);
  };
  if (kind == PlyKind::kAscii) {
    std::string s;
    if (extras) s += "1.5 2 7 8\n0.5 0\n";
    char buf[64];
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (extras) s += "200 ";
      for (int c = 0; c < 3; ++c) {
        std::snprintf(buf, sizeof buf, "%.9g ", static_cast<double>(p[i][c]));
        s += buf;
      }
      if (extras) s += (i % 2 ? "0 -3" : "2 1.5 2.5 -3");
      s += "\n";
    }
    s += "3 0 1 2\n";
    append(b, s);
    return b;
  }
  if (extras) {
    put(1.5f); b.push_back(2); put(std::int32_t(7)); put(std::int32_t(8));
    put(0.5f); b.push_back(0);
  }
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (extras) b.push_back(200);
    for (int c = 0; c < 3; ++c) {
      if (doubles) put(static_cast<double>(p[i][c]));
      else put(p[i][c]);
    }
    if (extras) {
      if (i % 2) {
        b.push_back(0);
      } else {
        b.push_back(2); put(1.5f); put(2.5f);
      }
      put(std::int16_t(-3));
    }
  }
  b.push_back(3); put(std::int32_t(0)); put(std::int32_t(1)); put(std::int32_t(2));
  return b;
}

}  // namespace asee::io::test
