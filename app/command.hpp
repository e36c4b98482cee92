#pragma once
// The CLI is thin: each subcommand file registers itself, parses its options,
// calls one library entry point and writes. See main.cpp for the error policy.
#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "hinflow/io/config.hpp"
#include "hinflow/io/json.hpp"
#include "schema.hpp"

namespace hinflow::io {
class MatReader;
}

namespace hinflow::app {

/// setup() adds the subcommand's options and returns the function that runs it.
using Setup = std::function<std::function<int()>(CLI::App&)>;

struct Command {
  std::string name, help;
  Setup setup;
};
std::vector<Command>& registry();

struct Register {
  Register(std::string name, std::string help, Setup setup);
};

/// Loads CONFIG (or an empty configuration when path is empty) and applies --set overrides.
/// The caller applies its own option overrides, then validate_config (schema.hpp) checks the
/// whole file before anything runs.
io::Config load_config(const std::string& path, const std::vector<std::string>& sets);

/// Adds the list of the configuration keys the command reads (from the schema) to its --help.
void describe_keys(CLI::App& sub, std::vector<std::string> sections);

/// The .h5 file written beside a .mat output: PATH with its extension replaced by .h5.
std::string h5_sibling(const std::string& path);

/// The scalar NAME of a .mat file as a model size (nmeas, ncon of a generalised plant): a
/// non-negative integer. The errors name the file as `file`; `absent` is the message's end when the
/// file has no variable NAME.
int read_size(const io::MatReader& r, const std::string& name, const std::string& file, const std::string& absent);

/// Prints JSON to stdout.
void print_json(const io::Json& j);

}  // namespace hinflow::app
