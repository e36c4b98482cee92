#include "command.hpp"

#include <iostream>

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

const std::vector<std::string>& known_sections() {
  static const std::vector<std::string> s{"channel", "freqresp", "stability", "design", "cfd", "report", "paper"};
  return s;
}

void print_json(const io::Json& j) { std::cout << j.dump(2) << std::endl; }

}  // namespace hinflow::app
