#pragma once
// The accepted values of a settings field, for the field lists that sit next to the
// settings structs: a struct's `template <class Fields> void VisitFields(Fields& f)` names
// each of its scenario keys, its unit and its range, and a reader (sim/scenario.cpp, the
// YAML engine) visits them. The core knows nothing of YAML; a field list is plain data.
//
// What a Fields visitor offers (every call returns whether the key was given):
//   Number(key, double&, range, scale = 1)     value = scale * the number
//   Numbers(key, Eigen vector&, range(s), scale = 1)
//   Int(key, int&, lo, hi), OddInt(...), Bool(key, bool&), Flag(key, bool&, yes, no)
//   Name(key, E&, values, name), Names(key, std::vector<E>&, values, name, noun)
//   Interval(key, double& lo, double& hi, range, scale, strict)   a [min, max] pair
//   Pose(key, Eigen::Isometry3d&, xyz_key, metre_per_unit, xyz ranges, rpy range, required)
//   Map(key, struct with VisitFields, or a callable taking the sub-visitor)
//   Check(ok, problem)                          the map itself is wrong

#include <cmath>
#include <limits>
#include <string>

namespace twinbench {

inline constexpr double kFieldRadPerDeg = M_PI / 180.0;  ///< scale of a *_deg key
inline constexpr double kFieldMetrePerMm = 1.0e-3;       ///< scale of a *_mm key

/// A number as written in messages: "0.05", "200", "1e7".
std::string FormatNumber(double x);

/// The accepted values of one number. NaN and infinities are never accepted.
struct FieldRange {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;   ///< (lo, hi] instead of [lo, hi]
  bool zero_too = false;  ///< 0 is accepted as well, outside [lo, hi]

  bool Contains(double x) const;
  /// "a number in (0, 200]", "0 or a number in [100, 1e8]", "a finite number".
  std::string Text() const;
};

inline FieldRange Closed(double lo, double hi) { return {lo, hi, false, false}; }
inline FieldRange AbsAtMost(double m) { return Closed(-m, m); }
inline FieldRange OpenClosed(double lo, double hi) { return {lo, hi, true, false}; }
inline FieldRange ZeroOr(FieldRange r) {
  r.zero_too = true;
  return r;
}
inline FieldRange AnyFinite() { return {}; }

}  // namespace twinbench
