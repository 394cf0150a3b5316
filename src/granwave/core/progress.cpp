#include "granwave/core/progress.hpp"

#include <unistd.h>

#include <cstdio>
#include <fmt/format.h>

namespace granwave {

Progress::Progress(bool quiet) : quiet_(quiet), terminal_(!quiet && ::isatty(STDERR_FILENO)) {}

Progress::Progress(bool quiet, Listener listener, std::chrono::milliseconds listener_interval)
    : Progress(quiet) {
  listener_ = std::move(listener);
  listener_interval_ = listener_interval;
}

void Progress::begin(const std::string& phase, std::int64_t total, const std::string& unit, Total kind) {
  phase_ = phase;
  unit_ = unit;
  total_ = total;
  at_most_ = kind == Total::AtMost;
  start_ = last_draw_ = last_told_ = std::chrono::steady_clock::now();
  if (listener_) listener_(phase_, 0, total_);
  if (!quiet_ && !terminal_) fmt::print(stderr, "[granwave] {}: started ({}{} {})\n", phase_, at_most_ ? "at most " : "", total_, unit_);
}

void Progress::update(std::int64_t done) {
  if (!terminal_ && !listener_) return;
  const auto now = std::chrono::steady_clock::now();
  if (listener_ && now - last_told_ >= listener_interval_) {
    last_told_ = now;
    listener_(phase_, done, total_);
  }
  if (!terminal_) return;
  if (now - last_draw_ < std::chrono::milliseconds(200)) return;
  last_draw_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double rate = elapsed > 0 ? done / elapsed : 0.0;
  if (at_most_) {  // it ends when it converges: no fraction, no ETA
    fmt::print(stderr, "\r{:<14} {} {} (at most {})  {:.3g} {}/s   ", phase_, done, unit_, total_, rate, unit_);
    std::fflush(stderr);
    return;
  }
  const double fraction = total_ > 0 ? std::min(1.0, static_cast<double>(done) / total_) : 0.0;
  const double eta = rate > 0 && total_ > done ? (total_ - done) / rate : 0.0;
  const int width = 30, filled = static_cast<int>(fraction * width);
  fmt::print(stderr, "\r{:<14} [{}{}] {:5.1f}%  {:.3g} {}/s  ETA {:.0f} s   ", phase_, std::string(filled, '#'),
             std::string(width - filled, '.'), 100 * fraction, rate, unit_, eta);
  std::fflush(stderr);
}

void Progress::end(const std::string& summary) {
  if (listener_) listener_(phase_, total_, total_);
  if (quiet_) return;
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  if (terminal_) fmt::print(stderr, "\r\033[K");
  fmt::print(stderr, "[granwave] {}: {} ({:.2f} s)\n", phase_, summary, elapsed);
}

void Progress::note(const std::string& line) const {
  if (!quiet_) fmt::print(stderr, "[granwave] {}\n", line);
}

}  // namespace granwave
