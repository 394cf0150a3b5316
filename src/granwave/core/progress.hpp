#pragma once
// Progress of a long phase. On a terminal: a bar with rate and ETA, redrawn at most a few
// times a second. Otherwise: one line when a phase starts and one when it ends. Quiet: none (the
// commands print their results; errors go to stderr as always). A listener (the Python module's
// progress callback) is told of every phase's start, of its progress at most every
// `listener_interval`, and of its end (done = total; for an AtMost phase, its bound), quiet or not.
#include <chrono>
#include <cstdint>
#include <functional>
#include <string>

namespace granwave {

class Progress {
 public:
  // phase, steps done, total steps of the phase; may throw, which ends the phase's loop.
  using Listener = std::function<void(const std::string& phase, std::int64_t done, std::int64_t total)>;
  explicit Progress(bool quiet = false);
  Progress(bool quiet, Listener listener, std::chrono::milliseconds listener_interval);
  // `total` is the phase's length, or with Total::AtMost its bound (a relaxation that stops when
  // it converges, long before its max_steps): "started (at most N steps)", no ETA.
  enum class Total { Exact, AtMost };
  void begin(const std::string& phase, std::int64_t total, const std::string& unit, Total kind = Total::Exact);
  void update(std::int64_t done);
  void end(const std::string& summary);
  // A one-off line in the log (not a phase).
  void note(const std::string& line) const;
  bool quiet() const { return quiet_; }

 private:
  bool quiet_;
  bool terminal_;
  std::string phase_, unit_;
  std::int64_t total_ = 0;
  bool at_most_ = false;
  std::chrono::steady_clock::time_point start_, last_draw_;
  Listener listener_;
  std::chrono::milliseconds listener_interval_{0};
  std::chrono::steady_clock::time_point last_told_;
};

}  // namespace granwave
