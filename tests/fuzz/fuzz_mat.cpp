// libFuzzer target: the .mat reader (MAT 5 files through matio) as the controller and plant
// readers use it (control::read_statespace_mat; hinflow synth's nmeas/ncon scalars).
// Input: the bytes of a .mat file. Only InputError is an acceptable failure.
// Seeds: tests/fuzz/corpus/mat (files written by hinflow's own MatWriter; make_seeds.cpp).
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#include "hinflow/control/statespace.hpp"
#include "hinflow/io/error.hpp"
#include "hinflow/io/matfile.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace hinflow;
  if (size > (1u << 20)) return -1;
  static const std::string path = "/tmp/hinflow_fuzz_mat_" + std::to_string(::getpid()) + ".mat";
  if (std::FILE* f = std::fopen(path.c_str(), "wb")) {
    if (size) std::fwrite(data, 1, size, f);
    std::fclose(f);
  } else {
    return 0;
  }
  try {
    (void)control::read_statespace_mat(path);
  } catch (const InputError&) {
  }
  try {
    io::MatReader r(path);
    for (const char* v : {"nmeas", "ncon", "A"})
      if (r.has(v)) (void)r.scalar(v);
  } catch (const InputError&) {
  }
  return 0;
}
