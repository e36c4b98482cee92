// libFuzzer target: the configuration reader with the schema.
//
// Input: TOML text, then any number of "--set key=value" assignments, each after a '\0'.
// What runs: what every command does with a configuration — parse, apply the overrides,
// validate the whole file against the program's schema (app/schema.cpp), then every stage's
// reader. The only acceptable failure is an InputError (a message for the user); any other
// exception, a crash, a leak or undefined behaviour is a bug.
// Seeds: tests/fuzz/corpus/config and examples/*.toml.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "hinflow/cfd/simulate.hpp"
#include "hinflow/channel/freqresp.hpp"
#include "hinflow/channel/model.hpp"
#include "hinflow/design/design.hpp"
#include "hinflow/io/error.hpp"
#include "hinflow/stability/schema.hpp"
#include "schema.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace hinflow;
  if (size > (1u << 16)) return -1;  // configurations are small; keep the search there
  const std::string in(reinterpret_cast<const char*>(data), size);
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (std::size_t z; (z = in.find('\0', start)) != std::string::npos; start = z + 1) parts.push_back(in.substr(start, z - start));
  parts.push_back(in.substr(start));
  try {
    io::Config c = io::Config::from_string(parts[0], "fuzz.toml");
    for (std::size_t i = 1; i < parts.size(); ++i) c.set(parts[i]);
    app::validate_config(c);
    stability::read_os_config(c);
    channel::read_model_parameters(c);
    channel::read_freqresp_job(c);
    design::read_design_parameters(c);
    cfd::read_simulation_config(c);
    (void)c.resolved_toml();
  } catch (const InputError&) {
  }
  return 0;
}
