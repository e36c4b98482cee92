#pragma once
// Shared by the io tests: the message of the InputError that f throws ("" if none).
#include <string>

#include "hinflow/io/error.hpp"

template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const hinflow::InputError& e) {
    return e.what();
  }
  return "";
}
