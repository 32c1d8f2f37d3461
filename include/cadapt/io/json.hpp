#pragma once
/// @file json.hpp
/// The pieces every JSON file cadapt writes is made of (metrics.json, identified.json,
/// excitation.json): one spelling of a number, a string and a list, so that the files agree.

#include <span>
#include <string>
#include <vector>

#include "cadapt/types.hpp"

namespace cadapt {

/// A number in shortest round-trip form; NaN and ±∞ (which JSON cannot hold) as `null`.
std::string json_number(double v);
/// A quoted string: quotes, backslashes and control characters escaped, every byte that is not
/// well-formed UTF-8 replaced by U+FFFD (names come from URDF files and configurations).
std::string json_string(const std::string& v);
/// json_string made safe inside an HTML <script> element (report.html): also '<', '>' and '&'
/// as \u escapes, and U+2028/U+2029.
std::string json_script_string(const std::string& v);
/// A list of numbers, each as json_number.
std::string json_array(std::span<const double> v);
inline std::string json_array(const std::vector<double>& v) {
  return json_array(std::span<const double>(v));
}
inline std::string json_array(const Vec& v) {
  return json_array(std::span<const double>(v.data(), static_cast<std::size_t>(v.size())));
}
/// A list of strings, each as json_string.
std::string json_array(const std::vector<std::string>& v);

}  // namespace cadapt
