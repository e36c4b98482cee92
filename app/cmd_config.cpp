// hinflow config check FILE [--set key=value]... [--json]   validate a configuration without running
// hinflow config defaults [--out FILE]                      the complete commented default file
//
// Both come from the schema (app/schema.cpp: each stage's section, declared in
// src/hinflow/<stage>/schema.cpp). `check` does what every command does before it runs: every
// section and key known, types and ranges, then each stage's cross-key checks.
// Exit status: 0 valid; 2 the first problem, one line naming the key.
#include <cstdio>

#include "command.hpp"
#include "hinflow/io/atomic.hpp"
#include "hinflow/io/error.hpp"

namespace hinflow::app {
namespace {

struct Args {
  std::string file, out;
  std::vector<std::string> sets;
  bool json = false;
};

Register reg("config", "check a configuration file, or write the complete commented default one", [](CLI::App& sub) {
  auto a = std::make_shared<Args>();
  sub.require_subcommand(1);
  CLI::App* check = sub.add_subcommand("check", "validate FILE against the schema without running anything (exit 2 on the first problem)");
  check->add_option("file", a->file, "TOML configuration")->required();
  check->add_option("--set", a->sets, "override a configuration key, e.g. --set channel.re=5000")->type_name("KEY=VALUE");
  check->add_flag("--json", a->json, "print the result and the sections found as JSON");
  CLI::App* defaults = sub.add_subcommand("defaults", "write every configuration key with its default, type, range and meaning");
  defaults->add_option("--out", a->out, "file to write (default: standard output)");
  sub.footer([] {
    std::vector<std::string> sections;
    for (const auto& s : config_schema().sections()) sections.push_back(s.name());
    return "\n" + config_schema().help(sections);
  });
  return [a, check, defaults]() {
    if (check->parsed()) {
      io::Config cfg = load_config(a->file, a->sets);
      validate_config(cfg);
      std::vector<std::string> sections;
      for (auto&& [k, v] : cfg.table()) sections.emplace_back(k.str());
      if (a->json) {
        io::Json j;
        j["file"] = a->file;
        j["valid"] = true;
        j["sections"] = sections;
        print_json(j);
      } else {
        std::string list;
        for (const auto& s : sections) list += (list.empty() ? "" : ", ") + s;
        std::printf("%s: valid (%s)\n", a->file.c_str(), list.empty() ? "no sections: every default" : list.c_str());
      }
      return 0;
    }
    const std::string text = config_schema().defaults_toml();
    if (a->out.empty()) std::fputs(text.c_str(), stdout);
    else io::write_text_atomic(a->out, text);
    return 0;
  };
});

}  // namespace
}  // namespace hinflow::app
