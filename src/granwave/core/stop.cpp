#include "granwave/core/stop.hpp"

#include <csignal>

#include "granwave/core/error.hpp"

namespace granwave {

namespace {

std::atomic<bool> g_stop{false};
std::atomic<int> g_signal{0};

extern "C" void on_stop_signal(int signal) {
  if (g_stop.load()) {  // the second one: the default action, now
    std::signal(signal, SIG_DFL);
    std::raise(signal);
    return;
  }
  g_signal.store(signal);  // before the flag: whoever sees the flag sees which signal it was
  g_stop.store(true);
}

}  // namespace

void install_stop_handlers() {
  std::signal(SIGINT, on_stop_signal);
  std::signal(SIGTERM, on_stop_signal);
}

const std::atomic<bool>& stop_flag() { return g_stop; }

bool stop_requested() { return g_stop.load(std::memory_order_relaxed); }

std::string stop_signal_name() {
  switch (g_signal.load()) {
    case SIGINT: return "SIGINT";
    case SIGTERM: return "SIGTERM";
    default: return "a signal";
  }
}

void throw_if_stop_requested(const std::string& during) {
  if (stop_requested()) throw Interrupted("stopped by " + stop_signal_name() + " during " + during);
}

void request_stop_for_test(bool stop) {
  g_stop.store(stop);
  g_signal.store(0);
}

}  // namespace granwave
