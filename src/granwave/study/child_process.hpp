#pragma once
// Running the figure scripts from a study (paper, sweep): a child process without a shell.
#include <string>
#include <vector>

#include "granwave/core/progress.hpp"

namespace granwave {

// Runs a program (no shell) and waits for it; a stop request is passed on to it (SIGTERM), and
// our own handlers stay in place meanwhile (std::system would ignore SIGINT). The exit status
// as a shell reports it: 128 + signal for a child killed by one. Throws Error if it cannot start.
// With `captured_stdout` the child's standard output goes there instead of ours (--quiet: a
// caller shows it only when the child fails); its standard error stays ours.
int run_child(const std::vector<std::string>& args, std::string* captured_stdout = nullptr);

// Prints the standard output run_child captured from a child that failed, on stderr, introduced
// by `what` (nothing if it wrote none).
void show_captured_output(const std::string& what, const std::string& captured_stdout);

// A study's figure script: announced on `progress` ("figures: <command>"), run with its output
// shown, or, when `progress` is quiet, captured and shown only if it fails. Its exit status.
int run_figure_script(const std::vector<std::string>& command, Progress& progress);

// The command line as one string, each word in double quotes (for messages).
std::string shell_words(const std::vector<std::string>& args);

}  // namespace granwave
