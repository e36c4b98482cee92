// hinflow — command-line front end.
//
// Exit status: 0 success; 1 command-line usage error; 2 bad input (InputError:
// one message naming the key, value or file); 3 internal error (a bug: please report);
// 4 the run diverged (simulate); 5 the design gives no robust-stability guarantee (gamma >= 1,
// outputs written for diagnosis); 128 + N stopped by signal N (SIGINT 130, SIGTERM 143) after
// writing its outputs and checkpoint.
#include <cstdio>
#include <exception>
#include <iostream>
#include <map>

#include <CLI/CLI.hpp>

#include "command.hpp"
#include "hinflow/io/error.hpp"
#include "hinflow/io/h5.hpp"
#include "hinflow/io/interrupt.hpp"
#include "hinflow/io/progress.hpp"
#include "hinflow/io/version.hpp"

int main(int argc, char** argv) {
  using namespace hinflow;
  io::set_command_line(argc, argv);
  CLI::App app{"hinflow — robust H-infinity feedback control of spatially developing 2-D channel flow\n"
               "(Baramov, Tutty & Rogers, IEEE TCST 2004). Run 'hinflow <command> --help' for details."};
  app.set_version_flag("--version", io::version_string());
  bool quiet = false;
  app.add_flag("-q,--quiet", quiet, "no progress bars");
  app.require_subcommand(1);
  std::map<CLI::App*, std::function<int()>> runs;
  for (auto& cmd : app::registry()) {
    CLI::App* sub = app.add_subcommand(cmd.name, cmd.help);
    runs[sub] = cmd.setup(*sub);
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);  // prints help/version, or the usage error
    return rc == 0 ? 0 : 1;
  }
  io::Progress::set_quiet(quiet);
  io::install_interrupt_handlers();
  try {
    for (auto& [sub, run] : runs)
      if (sub->parsed()) return run();
  } catch (const io::Interrupted& e) {
    std::fprintf(stderr, "hinflow: %s\n", e.what());
    return e.exit_status();
  } catch (const InputError& e) {
    std::fprintf(stderr, "hinflow: error: %s\n", e.what());
    return 2;
  } catch (const NumericalError& e) {
    std::fprintf(stderr, "hinflow: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hinflow: internal error: %s\n", e.what());
    return 3;
  }
  return 0;
}
