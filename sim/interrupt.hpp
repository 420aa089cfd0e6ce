#pragma once
// Stopping a writing command cleanly on SIGINT or SIGTERM. The handler only records the signal
// (an atomic store: nothing else is safe in a handler); the batch checks it between runs, a run
// at every tick and every 64th right-hand-side evaluation, merge between files. What was being
// written is then abandoned by unwinding: each AtomicFile removes its temporary, a staging
// directory is removed, no manifest is written, so the directory reads as unfinished. The
// command reports what it left and exits 128 + the signal (130 SIGINT, 143 SIGTERM). A second
// signal while that happens ends the process at once, with the signal's default action.
#include <stdexcept>
#include <string>

namespace wtsim::sim {

/// Installs the handler for SIGINT and SIGTERM for its lifetime and restores the previous ones
/// on destruction. One at a time (the CLI's writing commands create one each).
class InterruptHandler {
 public:
  InterruptHandler();
  ~InterruptHandler();
  InterruptHandler(const InterruptHandler&) = delete;
  InterruptHandler& operator=(const InterruptHandler&) = delete;
};

/// The signal received since the handler was installed (SIGINT or SIGTERM), 0 for none.
int interrupt_signal();
inline bool interrupted() { return interrupt_signal() != 0; }
/// True while an InterruptHandler is installed.
bool interrupt_handler_active();

/// "SIGINT", "SIGTERM", or "signal N".
std::string signal_name(int sig);

/// Thrown where work stops on a signal; `what()` says what was left (e.g. "12 of 40 runs
/// written, no manifest: the directory is unfinished").
class Interrupted : public std::runtime_error {
 public:
  Interrupted(int sig, const std::string& left) : std::runtime_error(left), signal_(sig) {}
  int signal() const { return signal_; }

 private:
  int signal_;
};

/// Throws Interrupted(interrupt_signal(), left) when a signal has arrived.
void throw_if_interrupted(const std::string& left);

}  // namespace wtsim::sim
