// Typed errors of the runtime, and what each means to a caller. The command line maps them to
// exit statuses in one place (runtime/cli/exit_status.hpp, called by main.cpp); the Python
// module raises ValueError for the first three.
//
//   InputError        bad input, found by the scene reader or a flag check before any work   -> 2
//   ModelError        bad input found only when the model is built from it (deep down)       -> 2
//   KernelError       a kernel set that does not fit the scene or the ABI, or cannot be made  -> 2
//   EnvironmentError  the machine cannot do it: write a file, run gnuplot, allocate            -> 2
//   PreconditionError a runtime function called against its contract: flexkane's bug         -> 1
//   Interrupted       a stop request (interrupt.hpp)                                -> 128 + signal
// Any other exception reaching the command line is a bug as well ("internal error", exit 1).
//
// A run that starts and then fails is no exception: it returns a RunResult with a FailureKind
// (ode_system.hpp), exit 1. No exception crosses a C callback (driver.cpp).
#pragma once

#include <stdexcept>
#include <string>

namespace flexkane {

// An InputError is bad input, found before any work: a value from a scene file (origin = the
// file, with its line and key) or from outside it (origin = the command-line flag or the API
// keyword that gave it), and what was expected.
struct InputError : std::runtime_error {
  // origin: "scenes/p.toml" or "--rtol"; line 0 when there is none; key "" when the origin is
  // the key itself (a flag) or the whole file; origin "" when the message names what it is
  // about itself (the parts of a sharded sweep that do not fit together).
  InputError(const std::string& origin, int line, const std::string& key, const std::string& what);
  std::string origin, key;
  int line;
  std::string what_expected;  // the message without its origin
};

// Bad input that reads well but is found only when the model is built from it: a load the
// kernel set has no term for, loads at two points, a Cholesky solve of a non-symmetric M, a
// quasi-static treatment without stretch modes, a mass matrix singular at rest, a scaling loop
// in a scene built in code, FE elements fewer than the load points. Still bad input (nothing
// was computed): exit 2. The message names the scene key or load, not a line. A kind of
// std::invalid_argument, which the callers that add the scene's name to it (flexkane simulate,
// the Python module) catch.
struct ModelError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

// A kernel set that does not fit (the scene's loads, the ABI's table, this runtime's parameter
// kinds), that cannot be made here (no generator, a compiler failure, an unwritable cache), or
// a kernel's non-FK_OK status outside a run's integration (set-up): exit 2.
struct KernelError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The environment cannot do what a command needs: an output directory or file that cannot be
// made or written (the message names the path), gnuplot missing or failing, memory GSL cannot
// allocate, a part this build was made without. Not the input's fault and not a computation's
// failure: exit 2, like bad input. Checked before any work where it can be (an output directory
// is probed first, flags.hpp); found later (a full disk), the files written whole before it stay.
struct EnvironmentError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A runtime function called outside its documented precondition (a state of the wrong size, a
// free scene given to the prescribed motion, a mode index below 1): no input can cause it, so
// it is flexkane's fault, not the user's: exit 1.
struct PreconditionError : std::logic_error {
  using std::logic_error::logic_error;
};

}  // namespace flexkane
