#include "core/math/field_range.hpp"

#include <cmath>
#include <cstdio>

namespace twinbench {

std::string FormatNumber(double x) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%g", x);
  std::string s(buf);
  // %g writes 1e+07; the YAML reader and a human both prefer 1e7.
  const auto e = s.find('e');
  if (e != std::string::npos) {
    std::string mantissa = s.substr(0, e);
    std::string exponent = s.substr(e + 1);
    const bool negative = !exponent.empty() && exponent[0] == '-';
    if (!exponent.empty() && (exponent[0] == '+' || exponent[0] == '-')) exponent.erase(0, 1);
    while (exponent.size() > 1 && exponent[0] == '0') exponent.erase(0, 1);
    s = mantissa + "e" + (negative ? "-" : "") + exponent;
  }
  return s;
}

bool FieldRange::Contains(double x) const {
  if (!std::isfinite(x)) return false;
  if (zero_too && x == 0.0) return true;
  return (lo_open ? x > lo : x >= lo) && x <= hi;
}

std::string FieldRange::Text() const {
  if (lo == -std::numeric_limits<double>::infinity() &&
      hi == std::numeric_limits<double>::infinity()) {
    return "a finite number";
  }
  const std::string interval =
      std::string(lo_open ? "(" : "[") + FormatNumber(lo) + ", " + FormatNumber(hi) + "]";
  return zero_too ? "0 or a number in " + interval : "a number in " + interval;
}

}  // namespace twinbench
