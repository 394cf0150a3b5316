#pragma once
// A request to stop (SIGINT, SIGTERM): every command that writes files installs the handlers and
// checks the request at its safe points (the relaxation's checks, the wave loop's steps, between
// the analysis phases, between the realisations of a study). There it throws Interrupted, so that
// its temporaries are removed by their owners and it can say what it kept; main exits 130.
//
// A second signal while the first is being honoured ends the process at once (the default
// action): a user who presses Ctrl-C twice is never kept waiting. What that leaves behind (a
// temporary `*.tmp-PID`) is removed by the next command on the folder (study/output_folder.hpp).
#include <atomic>
#include <string>

namespace granwave {

// Installs the SIGINT and SIGTERM handlers (idempotent).
void install_stop_handlers();
// The flag the handlers set (for loops that take a pointer to it, e.g. WaveOptions::stop).
const std::atomic<bool>& stop_flag();
bool stop_requested();
// The signal that asked to stop ("SIGINT", "SIGTERM"), or "a signal".
std::string stop_signal_name();
// Throws Interrupted("stopped by SIGINT during <during>") when a stop was requested.
void throw_if_stop_requested(const std::string& during);
// For tests: sets or clears the request as a signal would.
void request_stop_for_test(bool stop);

}  // namespace granwave
