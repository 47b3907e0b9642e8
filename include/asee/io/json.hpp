// SPDX-License-Identifier: MIT
// A minimal strict JSON (RFC 8259) parser for configuration files: objects, arrays, numbers
// (as double), strings with escapes (\uXXXX and surrogate pairs to UTF-8), true/false/null.
// Depth-limited and never throws, so it is safe on arbitrary bytes.
#pragma once

#include "asee/io/detail/parse_util.hpp"
#include "asee/io/read_result.hpp"

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace asee::io {

/// A parsed JSON value. Objects keep their keys in order (duplicate keys are a parse error).
struct JsonValue {
  enum class Type : std::uint8_t { kNull, kBool, kNumber, kString, kArray, kObject };
  Type type = Type::kNull;
  bool boolean = false;
  double number = 0.0;
  std::string string;
  std::vector<JsonValue> items;   ///< array elements, or object values
  std::vector<std::string> keys;  ///< object keys, parallel to items

  /// The value of `key` in an object, or nullptr.
  const JsonValue* find(std::string_view key) const {
    if (type != Type::kObject) return nullptr;
    for (std::size_t i = 0; i < keys.size(); ++i)
      if (keys[i] == key) return &items[i];
    return nullptr;
  }
};

/// Deepest nesting of arrays and objects accepted.
constexpr int kJsonMaxDepth = 64;

namespace detail {

class JsonParser {
 public:
  explicit JsonParser(std::string_view s) : s_(s) {}

  ReadResult parse(JsonValue& v) {
    ws();
    if (!value(v, 0)) return fail();
    ws();
    if (i_ != s_.size()) {
      err_ = "unexpected text after the value";
      return fail();
    }
    return ReadResult::success();
  }

 private:
  ReadResult fail() const {
    std::size_t line = 1, col = 1;
    for (std::size_t k = 0; k < i_ && k < s_.size(); ++k) {
      if (s_[k] == '\n') {
        ++line;
        col = 1;
      } else {
        ++col;
      }
    }
    return ReadResult::failure("json: " + err_ + " at line " + std::to_string(line) + " column " + std::to_string(col));
  }
  bool error(const char* msg) {
    if (err_.empty()) err_ = msg;
    return false;
  }
  void ws() {
    while (i_ < s_.size() && (s_[i_] == ' ' || s_[i_] == '\t' || s_[i_] == '\n' || s_[i_] == '\r')) ++i_;
  }
  bool eat(char c) {
    if (i_ < s_.size() && s_[i_] == c) {
      ++i_;
      return true;
    }
    return false;
  }
  bool literal(std::string_view word) {
    if (s_.substr(i_, word.size()) != word) return error("invalid literal");
    i_ += word.size();
    return true;
  }

  bool value(JsonValue& v, int depth) {
    if (i_ >= s_.size()) return error("unexpected end of input");
    const char c = s_[i_];
    switch (c) {
      case '{': return object(v, depth + 1);
      case '[': return array(v, depth + 1);
      case '"': v.type = JsonValue::Type::kString; return string(v.string);
      case 't': v.type = JsonValue::Type::kBool; v.boolean = true; return literal("true");
      case 'f': v.type = JsonValue::Type::kBool; v.boolean = false; return literal("false");
      case 'n': v.type = JsonValue::Type::kNull; return literal("null");
      default: v.type = JsonValue::Type::kNumber; return number(v.number);
    }
  }

  bool object(JsonValue& v, int depth) {
    if (depth > kJsonMaxDepth) return error("nesting deeper than 64");
    v.type = JsonValue::Type::kObject;
    ++i_;  // '{'
    ws();
    if (eat('}')) return true;
    for (;;) {
      ws();
      if (i_ >= s_.size() || s_[i_] != '"') return error("expected a string key");
      std::string key;
      if (!string(key)) return false;
      ws();
      if (!eat(':')) return error("expected ':'");
      ws();
      v.keys.push_back(std::move(key));
      v.items.emplace_back();
      if (!value(v.items.back(), depth)) return false;
      ws();
      if (eat(',')) continue;
      if (eat('}')) return unique_keys(v);
      return error(i_ >= s_.size() ? "unterminated object" : "expected ',' or '}'");
    }
  }

  /// Duplicate keys are an error; checked once per object in O(k log k) (fuzz-safe).
  bool unique_keys(const JsonValue& v) {
    if (v.keys.size() < 2) return true;
    std::vector<const std::string*> k;
    k.reserve(v.keys.size());
    for (const std::string& s : v.keys) k.push_back(&s);
    std::sort(k.begin(), k.end(), [](const std::string* a, const std::string* b) { return *a < *b; });
    for (std::size_t i = 1; i < k.size(); ++i)
      if (*k[i] == *k[i - 1]) {
        --i_;  // point at the closing brace
        err_ = "duplicate key " + quote(*k[i]) + " in object ending";
        return false;
      }
    return true;
  }

  bool array(JsonValue& v, int depth) {
    if (depth > kJsonMaxDepth) return error("nesting deeper than 64");
    v.type = JsonValue::Type::kArray;
    ++i_;  // '['
    ws();
    if (eat(']')) return true;
    for (;;) {
      ws();
      v.items.emplace_back();
      if (!value(v.items.back(), depth)) return false;
      ws();
      if (eat(',')) continue;
      if (eat(']')) return true;
      return error(i_ >= s_.size() ? "unterminated array" : "expected ',' or ']'");
    }
  }

  static int hex(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
  }
  bool hex4(unsigned& u) {
    if (s_.size() - i_ < 4) return error("truncated \\u escape");
    u = 0;
    for (int k = 0; k < 4; ++k) {
      const int h = hex(s_[i_ + static_cast<std::size_t>(k)]);
      if (h < 0) return error("bad \\u escape");
      u = u * 16 + static_cast<unsigned>(h);
    }
    i_ += 4;
    return true;
  }
  static void utf8(unsigned cp, std::string& out) {
    if (cp < 0x80) {
      out += static_cast<char>(cp);
    } else if (cp < 0x800) {
      out += static_cast<char>(0xC0 | (cp >> 6));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    } else if (cp < 0x10000) {
      out += static_cast<char>(0xE0 | (cp >> 12));
      out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    } else {
      out += static_cast<char>(0xF0 | (cp >> 18));
      out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
      out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    }
  }

  bool string(std::string& out) {
    ++i_;  // '"'
    out.clear();
    for (;;) {
      if (i_ >= s_.size()) return error("unterminated string");
      const char c = s_[i_++];
      if (c == '"') return true;
      if (static_cast<unsigned char>(c) < 0x20) return error("control character in string");
      if (c != '\\') {
        out += c;
        continue;
      }
      if (i_ >= s_.size()) return error("unterminated string");
      const char e = s_[i_++];
      switch (e) {
        case '"': out += '"'; break;
        case '\\': out += '\\'; break;
        case '/': out += '/'; break;
        case 'b': out += '\b'; break;
        case 'f': out += '\f'; break;
        case 'n': out += '\n'; break;
        case 'r': out += '\r'; break;
        case 't': out += '\t'; break;
        case 'u': {
          unsigned u = 0;
          if (!hex4(u)) return false;
          if (u >= 0xDC00 && u <= 0xDFFF) return error("lone low surrogate");
          if (u >= 0xD800 && u <= 0xDBFF) {
            unsigned lo = 0;
            if (!eat('\\') || !eat('u') || !hex4(lo) || lo < 0xDC00 || lo > 0xDFFF)
              return error("high surrogate without low surrogate");
            u = 0x10000 + ((u - 0xD800) << 10) + (lo - 0xDC00);
          }
          utf8(u, out);
          break;
        }
        default: return error("bad escape");
      }
    }
  }

  bool number(double& d) {
    const std::size_t start = i_;
    auto digit = [&] { return i_ < s_.size() && s_[i_] >= '0' && s_[i_] <= '9'; };
    eat('-');
    if (!digit()) return error("invalid value");
    if (s_[i_] == '0') {
      ++i_;
    } else {
      while (digit()) ++i_;
    }
    if (eat('.')) {
      if (!digit()) return error("digit expected after '.'");
      while (digit()) ++i_;
    }
    if (i_ < s_.size() && (s_[i_] == 'e' || s_[i_] == 'E')) {
      ++i_;
      if (!eat('+')) eat('-');
      if (!digit()) return error("digit expected in exponent");
      while (digit()) ++i_;
    }
    const auto r = std::from_chars(s_.data() + start, s_.data() + i_, d, std::chars_format::general);
    if (r.ec == std::errc::result_out_of_range) {
      i_ = start;
      return error("number out of range");
    }
    if (r.ec != std::errc() || r.ptr != s_.data() + i_) {
      i_ = start;
      return error("invalid number");
    }
    return true;
  }

  std::string_view s_;
  std::size_t i_ = 0;
  std::string err_;
};

}  // namespace detail

/// Parse `text` as one JSON value into `out`. Errors say what and where ("json: expected ':' at
/// line 3 column 7"). Never throws.
inline ReadResult parse_json(std::string_view text, JsonValue& out) {
  out = JsonValue{};
  return detail::guarded("json", [&] { return detail::JsonParser(text).parse(out); });
}

}  // namespace asee::io
