#include "sim/interrupt.hpp"

#include <signal.h>

#include <atomic>

namespace wtsim::sim {

namespace {

std::atomic<int> g_signal{0};
std::atomic<bool> g_active{false};
static_assert(std::atomic<int>::is_always_lock_free, "the handler needs a lock-free flag");

struct sigaction g_old_int {}, g_old_term {};

extern "C" void on_stop_signal(int sig) {
  int none = 0;
  if (g_signal.compare_exchange_strong(none, sig)) return;
  // A second signal: the default action now (both calls are async-signal-safe).
  ::signal(sig, SIG_DFL);
  ::raise(sig);
}

}  // namespace

InterruptHandler::InterruptHandler() {
  g_signal.store(0);
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sigaddset(&sa.sa_mask, SIGINT);
  sigaddset(&sa.sa_mask, SIGTERM);
  sa.sa_flags = SA_RESTART;  // no EINTR in the I/O of the threads the signal lands on
  sigaction(SIGINT, &sa, &g_old_int);
  sigaction(SIGTERM, &sa, &g_old_term);
  g_active.store(true);
}

InterruptHandler::~InterruptHandler() {
  g_active.store(false);
  sigaction(SIGINT, &g_old_int, nullptr);
  sigaction(SIGTERM, &g_old_term, nullptr);
}

int interrupt_signal() { return g_signal.load(std::memory_order_relaxed); }
bool interrupt_handler_active() { return g_active.load(); }

std::string signal_name(int sig) {
  if (sig == SIGINT) return "SIGINT";
  if (sig == SIGTERM) return "SIGTERM";
  return "signal " + std::to_string(sig);
}

void throw_if_interrupted(const std::string& left) {
  if (const int sig = interrupt_signal()) throw Interrupted(sig, left);
}

}  // namespace wtsim::sim
