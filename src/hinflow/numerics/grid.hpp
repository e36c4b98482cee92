#pragma once
// hinflow::numerics — the sample grids (frequency grids of every stage), in one place.
//
// Each returns n points with both ends included (n >= 2); the formulas are fixed so that a grid
// is the same to the last bit wherever it is built.
#include <cmath>
#include <vector>

namespace hinflow::numerics {

/// lo + (hi - lo) i / (n - 1), i = 0 .. n-1.
inline std::vector<double> linear_grid(double lo, double hi, int n) {
  std::vector<double> w;
  for (int i = 0; i < n; ++i) w.push_back(lo + (hi - lo) * i / (n - 1));
  return w;
}

/// 10^(a + (b - a) i / (n - 1)), i = 0 .. n-1: n points from 10^a to 10^b, evenly spaced in log.
inline std::vector<double> decade_grid(double a, double b, int n) {
  std::vector<double> w;
  for (int i = 0; i < n; ++i) w.push_back(std::pow(10.0, a + (b - a) * i / (n - 1)));
  return w;
}

/// lo (hi / lo)^(i / (n - 1)), i = 0 .. n-1: n points from lo to hi (> lo > 0), evenly spaced in log.
inline std::vector<double> log_grid(double lo, double hi, int n) {
  std::vector<double> w;
  for (int i = 0; i < n; ++i) w.push_back(lo * std::pow(hi / lo, double(i) / (n - 1)));
  return w;
}

}  // namespace hinflow::numerics
