#include "flexkane/interrupt.hpp"

#include <atomic>
#include <csignal>

namespace flexkane {
namespace {

// Lock-free, so the handler may store into it (a volatile sig_atomic_t would do for the handler,
// but the step loops of other threads read it too).
std::atomic<int> g_signal{0};
static_assert(std::atomic<int>::is_always_lock_free);
std::atomic<InterruptPoll> g_poll{nullptr};

extern "C" void on_stop_signal(int signal) {
  int none = 0;
  if (g_signal.compare_exchange_strong(none, signal)) return;
  // A second signal: the user insists. The default action ends the process now (no clean-up).
  std::signal(signal, SIG_DFL);
  std::raise(signal);
}

}  // namespace

void install_interrupt_handlers() {
  struct sigaction action {};
  action.sa_handler = on_stop_signal;
  sigemptyset(&action.sa_mask);
  // SA_RESTART: reads and writes in progress carry on; the waits that must see the signal poll.
  action.sa_flags = SA_RESTART;
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

int interrupt_signal() noexcept {
  if (const int s = g_signal.load(std::memory_order_relaxed)) return s;
  if (const InterruptPoll poll = g_poll.load(std::memory_order_relaxed))
    if (const int s = poll()) {
      request_interrupt(s);
      return g_signal.load(std::memory_order_relaxed);
    }
  return 0;
}

void set_interrupt_poll(InterruptPoll poll) noexcept { g_poll.store(poll); }

void request_interrupt(int signal) noexcept {
  int none = 0;
  g_signal.compare_exchange_strong(none, signal);
}

void clear_interrupt() noexcept { g_signal.store(0); }

std::string signal_name(int signal) {
  if (signal == SIGINT) return "SIGINT";
  if (signal == SIGTERM) return "SIGTERM";
  return "signal " + std::to_string(signal);
}

Interrupted::Interrupted(int signal_number, const std::string& during)
    : std::runtime_error("interrupted by " + signal_name(signal_number) +
                         (during.empty() ? "" : " " + during)),
      signal(signal_number) {}

void throw_if_interrupted(const std::string& during) {
  if (const int s = interrupt_signal()) throw Interrupted(s, during);
}

}  // namespace flexkane
