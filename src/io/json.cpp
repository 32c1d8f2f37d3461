#include "cadapt/io/json.hpp"

#include <fmt/format.h>

#include <cmath>

namespace cadapt {

namespace {
// Length of the well-formed UTF-8 sequence at s[i] (1–4), or 0 if it is not one (a stray
// continuation byte, an overlong form, a surrogate, beyond U+10FFFF, cut short).
std::size_t utf8_length(const std::string& s, std::size_t i) {
  const auto b = [&](std::size_t k) { return static_cast<unsigned char>(s[i + k]); };
  const unsigned char c = b(0);
  const std::size_t len = c < 0x80           ? 1
                          : (c >> 5) == 0x6  ? 2
                          : (c >> 4) == 0xE  ? 3
                          : (c >> 3) == 0x1E ? 4
                                             : 0;
  if (len == 0 || i + len > s.size()) return 0;
  for (std::size_t k = 1; k < len; ++k) {
    if ((b(k) & 0xC0) != 0x80) return 0;
  }
  if (len == 2 && c < 0xC2) return 0;                   // overlong
  if (len == 3 && c == 0xE0 && b(1) < 0xA0) return 0;   // overlong
  if (len == 3 && c == 0xED && b(1) >= 0xA0) return 0;  // surrogate
  if (len == 4 && (c > 0xF4 || (c == 0xF0 && b(1) < 0x90) || (c == 0xF4 && b(1) >= 0x90))) {
    return 0;  // overlong, > U+10FFFF
  }
  return len;
}

}  // namespace

std::string json_number(double v) {
  if (!std::isfinite(v)) return "null";
  return fmt::format("{}", v);
}
namespace {
// A JSON string: names come from URDF files, so every quote, backslash and control character is
// escaped and any byte that is not well-formed UTF-8 becomes U+FFFD; for a <script> element also
// '<', '>', '&' (so neither "</script>" nor "<!--" can appear) and U+2028/U+2029.
std::string escaped(const std::string& v, bool script) {
  std::string s = "\"";
  for (std::size_t i = 0; i < v.size();) {
    const auto c = static_cast<unsigned char>(v[i]);
    const std::size_t len = utf8_length(v, i);
    if (len == 0) {
      s += "\\ufffd";
      ++i;
      continue;
    }
    const bool separator = script && len == 3 && c == 0xE2 &&
                           static_cast<unsigned char>(v[i + 1]) == 0x80 &&
                           (static_cast<unsigned char>(v[i + 2]) == 0xA8 ||
                            static_cast<unsigned char>(v[i + 2]) == 0xA9);
    if (c == '"' || c == '\\') {
      s += '\\';
      s += v[i];
    } else if (c < 0x20 || c == 0x7f || (script && (c == '<' || c == '>' || c == '&'))) {
      s += fmt::format("\\u{:04x}", c);
    } else if (separator) {
      s += static_cast<unsigned char>(v[i + 2]) == 0xA8 ? "\\u2028" : "\\u2029";
    } else {
      s.append(v, i, len);
    }
    i += len;
  }
  return s + '"';
}
}  // namespace

std::string json_string(const std::string& v) { return escaped(v, false); }
std::string json_script_string(const std::string& v) { return escaped(v, true); }
std::string json_array(const std::vector<std::string>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + json_string(v[i]);
  return s + "]";
}
std::string json_array(std::span<const double> v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + json_number(v[i]);
  return s + "]";
}

}  // namespace cadapt
