#pragma once
// Small order statistics shared by the core and the tools.

#include <algorithm>
#include <vector>

namespace twinbench {

/// The upper median (element n/2 of the sorted values); 0 for no values.
inline double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const auto mid = v.begin() + v.size() / 2;
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

}  // namespace twinbench
