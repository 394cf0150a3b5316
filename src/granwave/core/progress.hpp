#pragma once
// Progress of a long phase. On a terminal: a bar with rate and ETA, redrawn at most a few
// times a second. Otherwise (or quiet): one line when a phase starts and one when it ends.
#include <chrono>
#include <cstdint>
#include <string>

namespace granwave {

class Progress {
 public:
  explicit Progress(bool quiet = false);
  void begin(const std::string& phase, std::int64_t total, const std::string& unit);
  void update(std::int64_t done);
  void end(const std::string& summary);
  // A one-off line in the log (not a phase).
  void note(const std::string& line) const;

 private:
  bool quiet_;
  bool terminal_;
  std::string phase_, unit_;
  std::int64_t total_ = 0;
  std::chrono::steady_clock::time_point start_, last_draw_;
};

}  // namespace granwave
