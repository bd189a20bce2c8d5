// The one mapping of the exceptions that reach the command line to exit statuses and messages
// (docs/spec.md "Command line and files", docs/architecture.md "Failures and errors"). A
// subcommand returns kOk or kFailed from its own logic; every kBadInput, and every status of an
// exception, comes from here.
#pragma once

#include <iosfwd>
#include <string>

namespace flexkane::cli {

constexpr int kOk = 0, kFailed = 1, kBadInput = 2;

// Called inside a catch block: writes the message after prefix ("flexkane plot: ") to err and
// returns the exit status of the exception being handled:
//   InputError, ModelError, KernelError, EnvironmentError, std::bad_alloc   2
//   the generator's SpecError and EmitError (flexkane generate, flexkane-gen) 2
//   Interrupted                                                             128 + signal
//   PreconditionError, any other exception ("internal error")              1
int exit_status_of_current_exception(const std::string& prefix, std::ostream& err);

}  // namespace flexkane::cli
