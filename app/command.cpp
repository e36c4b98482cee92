#include "command.hpp"

#include <cmath>
#include <iostream>

#include "hinflow/io/error.hpp"
#include "hinflow/io/matfile.hpp"

namespace hinflow::app {

std::vector<Command>& registry() {
  static std::vector<Command> r;
  return r;
}

Register::Register(std::string name, std::string help, Setup setup) {
  registry().push_back({std::move(name), std::move(help), std::move(setup)});
}

io::Config load_config(const std::string& path, const std::vector<std::string>& sets) {
  io::Config c = path.empty() ? io::Config::from_string("", "<defaults>") : io::Config::from_file(path);
  for (const auto& s : sets) c.set(s);
  return c;
}

void describe_keys(CLI::App& sub, std::vector<std::string> sections) {
  sub.footer([sections]() { return "\n" + config_schema().help(sections); });
}

void print_json(const io::Json& j) { std::cout << j.dump(2) << std::endl; }

int read_size(const io::MatReader& r, const std::string& name, const std::string& file, const std::string& absent) {
  require(r.has(name), file + ": " + absent);
  const double v = r.scalar(name);
  require(v >= 0 && v == std::floor(v), file + ": variable '" + name + "' must be a non-negative integer");
  return static_cast<int>(v);
}

std::string h5_sibling(const std::string& path) {
  const auto dot = path.find_last_of('.');
  const auto slash = path.find_last_of('/');
  const bool has_ext = dot != std::string::npos && (slash == std::string::npos || dot > slash);
  return (has_ext ? path.substr(0, dot) : path) + ".h5";
}

}  // namespace hinflow::app
