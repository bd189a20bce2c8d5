// SIGINT and SIGTERM as a request to stop: the handler only stores the signal in a lock-free
// atomic (async-signal-safe); the step loops, the child-process waits and the batch loops read
// it and stop at the next step. A run then keeps what it computed (status "interrupted") and the
// command line exits 128 + the signal (130, 143). A second signal ends the process at once.
#pragma once

#include <stdexcept>
#include <string>

namespace flexkane {

// Installs the handlers for SIGINT and SIGTERM (the command line does, once; a library user who
// wants the same behaviour may too). Without them the signals keep their default action.
void install_interrupt_handlers();

// 0, or the signal that asked the process to stop (SIGINT, SIGTERM).
int interrupt_signal() noexcept;
// What the handler does; also for tests and for hosts with their own signal handling.
void request_interrupt(int signal) noexcept;
// Forgets a request (tests; a host that has dealt with one).
void clear_interrupt() noexcept;

// A host with signal handling of its own (the Python module: Python's SIGINT handler only sets a
// flag that the interpreter acts on between bytecodes) gives a poll: while no request is stored,
// interrupt_signal() calls it, and a non-zero signal it returns becomes the request. It is called
// from every thread that checks for a stop (before every step): keep it cheap, and rate-limit
// anything that is not. Null: none (the default).
using InterruptPoll = int (*)() noexcept;
void set_interrupt_poll(InterruptPoll poll) noexcept;

// "SIGINT", "SIGTERM", "signal N".
std::string signal_name(int signal);

// Thrown where a computation that cannot keep a partial result (a kernel build, a batch of runs)
// stops on a request. Not a failure of the computation: the command line exits 128 + signal.
struct Interrupted : std::runtime_error {
  explicit Interrupted(int signal, const std::string& during);
  int signal;
};

// Throws Interrupted (saying what was stopped) when a stop was requested.
void throw_if_interrupted(const std::string& during);

}  // namespace flexkane
