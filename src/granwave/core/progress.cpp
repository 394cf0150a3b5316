#include "granwave/core/progress.hpp"

#include <unistd.h>

#include <cstdio>
#include <fmt/format.h>

namespace granwave {

Progress::Progress(bool quiet) : quiet_(quiet), terminal_(!quiet && ::isatty(STDERR_FILENO)) {}

void Progress::begin(const std::string& phase, std::int64_t total, const std::string& unit) {
  phase_ = phase;
  unit_ = unit;
  total_ = total;
  start_ = last_draw_ = std::chrono::steady_clock::now();
  if (!quiet_ && !terminal_) fmt::print(stderr, "[granwave] {}: started ({} {})\n", phase_, total_, unit_);
}

void Progress::update(std::int64_t done) {
  if (!terminal_) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - last_draw_ < std::chrono::milliseconds(200)) return;
  last_draw_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double rate = elapsed > 0 ? done / elapsed : 0.0;
  const double fraction = total_ > 0 ? std::min(1.0, static_cast<double>(done) / total_) : 0.0;
  const double eta = rate > 0 && total_ > done ? (total_ - done) / rate : 0.0;
  const int width = 30, filled = static_cast<int>(fraction * width);
  fmt::print(stderr, "\r{:<14} [{}{}] {:5.1f}%  {:.3g} {}/s  ETA {:.0f} s   ", phase_, std::string(filled, '#'),
             std::string(width - filled, '.'), 100 * fraction, rate, unit_, eta);
  std::fflush(stderr);
}

void Progress::end(const std::string& summary) {
  if (quiet_) return;
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  if (terminal_) fmt::print(stderr, "\r\033[K");
  fmt::print(stderr, "[granwave] {}: {} ({:.2f} s)\n", phase_, summary, elapsed);
}

void Progress::note(const std::string& line) const {
  if (!quiet_) fmt::print(stderr, "[granwave] {}\n", line);
}

}  // namespace granwave
