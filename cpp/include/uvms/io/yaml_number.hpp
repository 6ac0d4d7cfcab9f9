#pragma once
/// @file
/// The one piece of YAML formatting yaml-cpp's emitter lacks: a double in the shortest text that
/// reads back to the same double (std::to_chars), so that writing then reading a scenario is
/// exact; .inf, -.inf and .nan as in YAML.

#include <charconv>
#include <cmath>
#include <string>

namespace uvms::detail {

inline std::string yaml_number(double x) {
  if (std::isnan(x)) return ".nan";
  if (std::isinf(x)) return x > 0 ? ".inf" : "-.inf";
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, res.ptr);
}

}  // namespace uvms::detail
