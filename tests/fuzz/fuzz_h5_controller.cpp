// libFuzzer target: the HDF5 readers of models and frequency data — controllers and plants
// (control::read_statespace_h5, as written by hinflow design / write_statespace_h5) and
// frequency-response files (channel::read_frequency_response, as written by hinflow freqresp).
// Input: operations on a valid template file (h5_mutator.hpp): the file is always valid
// HDF5, its content anything. Only InputError is an acceptable failure.
// Seeds: tests/fuzz/corpus/h5_controller (the empty input is the untouched template).
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <string>

#include "h5_mutator.hpp"
#include "hinflow/channel/freqresp.hpp"
#include "hinflow/control/statespace.hpp"
#include "hinflow/io/error.hpp"

using hinflow::fuzz::H5Object;

namespace {
std::vector<H5Object> make_template() {
  using hinflow::fuzz::real_object;
  std::vector<H5Object> t{real_object("A", {3, 3}, {-1, 0.5, 0, 0, -2, 0.1, 0.3, 0, -0.5}),
                          real_object("B", {3, 2}, {1, 0, 0, 1, 0.5, 0.5}), real_object("C", {2, 3}, {1, 0, 1, 0, 1, 0}),
                          real_object("D", {2, 2}, {0, 0, 0, 0.1}), real_object("omega", {3}, {0.1, 0.22, 0.5}),
                          real_object("x", {4}, {0, 1, 2, 3})};
  H5Object g = real_object("G_uz", {3, 4}, std::vector<double>(24, 0.25));
  g.kind = H5Object::Complex;
  hinflow::fuzz::fit_values(g);
  t.push_back(g);
  return t;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace hinflow;
  if (size > 4096) return -1;
  static const std::vector<H5Object> tmpl = make_template();
  static const std::vector<std::string> dict{"A", "B", "C", "D", "omega", "x", "G_uz", "/g/A", "nmeas"};
  static const std::string path = "/tmp/hinflow_fuzz_h5c_" + std::to_string(::getpid()) + ".h5";
  std::vector<H5Object> objs = tmpl;
  FuzzedDataProvider in(data, size);
  fuzz::mutate(objs, in, dict);
  fuzz::write_h5(objs, path);
  try {
    (void)control::read_statespace_h5(path);
  } catch (const InputError&) {
  }
  try {
    (void)channel::read_frequency_response(path);
  } catch (const InputError&) {
  }
  return 0;
}
