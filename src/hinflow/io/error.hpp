#pragma once
// hinflow::io — errors shared by every stage.
//
// InputError is what a user can fix: a bad key, a bad value, a missing file, a
// plant that breaks an assumption. NumericalError is a method that cannot go on with
// these numbers: a Riccati equation without a stabilising solution at this gamma, a
// level at or below the optimum, a search that found no controller. It is neither bad
// input nor a bug, and it is what the library's callers catch and record (a rejected
// gamma, a level without parametrisation); they never catch InputError. The CLI prints
// either message (one line, naming the culprit and what to change) and exits with
// status 2. Anything else is a bug and exits with 3.
#include <cstdio>
#include <stdexcept>
#include <string>

namespace hinflow {

class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class NumericalError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Throws InputError(message) unless cond holds.
inline void require(bool cond, const std::string& message) {
  if (!cond) throw InputError(message);
}

/// A number in a message: printf's %g with `digits` significant digits ("0.9500", "1e-08").
inline std::string number_text(double x, int digits = 4) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*g", digits, x);
  return buf;
}

}  // namespace hinflow
