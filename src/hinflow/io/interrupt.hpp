#pragma once
// hinflow::io — cooperative interruption (SIGINT, SIGTERM).
//
// Purpose
//   Long runs (simulate, design, study) stop cleanly when asked: the handler only sets a
//   flag; the run checks stop_requested() at safe points (between time steps, between
//   design stages, between study points), writes its checkpoint and its complete outputs,
//   then throws Interrupted. The CLI turns Interrupted into the conventional exit status
//   128 + signal (130 for SIGINT, 143 for SIGTERM). A second signal of the same kind
//   while the first is being handled takes the default action (immediate termination),
//   so a user can always force the stop.
// Errors
//   Interrupted (not an InputError): carries the signal number.
#include <stdexcept>
#include <string>

namespace hinflow::io {

/// Installs the SIGINT/SIGTERM handlers (idempotent). Called by the CLI before a run.
void install_interrupt_handlers();
/// True once SIGINT or SIGTERM has arrived (or request_stop() was called).
bool stop_requested();
/// The signal that asked for the stop, 0 if none.
int stop_signal();
/// Asks for a stop as if signal sig had arrived (tests).
void request_stop(int sig);
/// Clears the request (tests).
void clear_stop_request();

/// Thrown at a safe point after the outputs and checkpoint are written.
class Interrupted : public std::runtime_error {
 public:
  explicit Interrupted(int sig, const std::string& what) : std::runtime_error(what), signal_(sig) {}
  int signal() const { return signal_; }
  /// 128 + signal, the shell's convention.
  int exit_status() const { return 128 + signal_; }

 private:
  int signal_;
};

/// Throws Interrupted(stop_signal(), where + ": stopped by signal N, " + state) when a stop is
/// requested; state says what the stopped command left (default: nothing written).
void throw_if_stop_requested(const std::string& where,
                             const std::string& state = "nothing written (run the command again)");

}  // namespace hinflow::io
