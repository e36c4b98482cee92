#pragma once
// hinflow::io::Progress — a progress bar with ETA on stderr.
//
// Thread-safe tick(); redraws at most every 0.25 s. On a terminal it redraws one
// line; otherwise it prints a line every 10 %. Quiet when HINFLOW_QUIET is set or
// set_quiet(true) was called (the CLI's --quiet, and the tests).
#include <atomic>
#include <chrono>
#include <mutex>
#include <string>

namespace hinflow::io {

class Progress {
 public:
  Progress(long total, std::string label);
  ~Progress();
  void tick(long n = 1);
  void finish();
  static void set_quiet(bool q);
  /// True after set_quiet(true) or when HINFLOW_QUIET is set (for commands that print their own lines).
  static bool is_quiet();

 private:
  void draw(long done, bool final);
  long total_;
  std::string label_;
  std::atomic<long> done_{0};
  std::mutex mutex_;
  std::chrono::steady_clock::time_point start_, last_;
  int last_decile_ = -1;
  bool tty_, finished_ = false, quiet_;
};

}  // namespace hinflow::io
