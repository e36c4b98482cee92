#include "hinflow/io/interrupt.hpp"

#include <atomic>
#include <csignal>

namespace hinflow::io {
namespace {

std::atomic<int> g_signal{0};

extern "C" void on_signal(int sig) {
  g_signal.store(sig);
  // The next signal of this kind terminates at once (the user insists).
  std::signal(sig, SIG_DFL);
}

}  // namespace

void install_interrupt_handlers() {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
}

bool stop_requested() { return g_signal.load() != 0; }
int stop_signal() { return g_signal.load(); }
void request_stop(int sig) { g_signal.store(sig); }
void clear_stop_request() { g_signal.store(0); }

void throw_if_stop_requested(const std::string& where, const std::string& state) {
  if (const int s = g_signal.load(); s != 0)
    throw Interrupted(s, where + ": stopped by signal " + std::to_string(s) + ", " + state);
}

}  // namespace hinflow::io
