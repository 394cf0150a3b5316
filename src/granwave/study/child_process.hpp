#pragma once
// Running the figure scripts from a study (paper, sweep): a child process without a shell.
#include <string>
#include <vector>

namespace granwave {

// Runs a program (no shell) and waits for it; a stop request is passed on to it (SIGTERM), and
// our own handlers stay in place meanwhile (std::system would ignore SIGINT). The exit status
// as a shell reports it: 128 + signal for a child killed by one. Throws Error if it cannot start.
int run_child(const std::vector<std::string>& args);

// The command line as one string, each word in double quotes (for messages).
std::string shell_words(const std::vector<std::string>& args);

}  // namespace granwave
