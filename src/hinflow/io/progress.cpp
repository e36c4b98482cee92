#include "hinflow/io/progress.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>

namespace hinflow::io {
namespace {
std::atomic<bool> g_quiet{false};
std::string fmt_time(double s) {
  char buf[32];
  if (s < 0 || s > 1e7) return "--:--";
  int t = static_cast<int>(s + 0.5);
  if (t >= 3600) std::snprintf(buf, sizeof buf, "%d:%02d:%02d", t / 3600, (t / 60) % 60, t % 60);
  else std::snprintf(buf, sizeof buf, "%02d:%02d", t / 60, t % 60);
  return buf;
}
}  // namespace

void Progress::set_quiet(bool q) { g_quiet = q; }
bool Progress::is_quiet() { return g_quiet || std::getenv("HINFLOW_QUIET") != nullptr; }

Progress::Progress(long total, std::string label)
    : total_(total > 0 ? total : 1), label_(std::move(label)),
      start_(std::chrono::steady_clock::now()), last_(start_),
      tty_(::isatty(2) != 0), quiet_(g_quiet || std::getenv("HINFLOW_QUIET") != nullptr) {}

Progress::~Progress() { finish(); }

void Progress::tick(long n) {
  long done = done_.fetch_add(n) + n;
  if (quiet_) return;
  auto now = std::chrono::steady_clock::now();
  std::unique_lock lock(mutex_, std::try_to_lock);
  if (!lock.owns_lock()) return;
  if (tty_ && now - last_ < std::chrono::milliseconds(250) && done < total_) return;
  last_ = now;
  draw(done, false);
}

void Progress::finish() {
  if (finished_) return;
  finished_ = true;
  if (quiet_) return;
  std::lock_guard lock(mutex_);
  draw(done_.load(), true);
}

void Progress::draw(long done, bool final) {
  double frac = static_cast<double>(done) / static_cast<double>(total_);
  if (frac > 1) frac = 1;
  double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  double eta = frac > 0 ? el * (1 - frac) / frac : -1;
  if (tty_) {
    int width = 30, fill = static_cast<int>(frac * width);
    std::string bar(static_cast<std::size_t>(fill), '#');
    bar += std::string(static_cast<std::size_t>(width - fill), '.');
    std::fprintf(stderr, "\r%-18s [%s] %3d%% %ld/%ld  elapsed %s  ETA %s%s", label_.c_str(), bar.c_str(),
                 static_cast<int>(frac * 100), done, total_, fmt_time(el).c_str(), fmt_time(eta).c_str(),
                 final ? "\n" : "");
  } else {
    int decile = static_cast<int>(frac * 10);
    if (decile == last_decile_ && !final) return;
    if (final && decile == last_decile_ && decile == 10) return;
    last_decile_ = decile;
    std::fprintf(stderr, "%s: %3d%% (%ld/%ld) elapsed %s ETA %s\n", label_.c_str(), static_cast<int>(frac * 100),
                 done, total_, fmt_time(el).c_str(), fmt_time(eta).c_str());
  }
  std::fflush(stderr);
}

}  // namespace hinflow::io
