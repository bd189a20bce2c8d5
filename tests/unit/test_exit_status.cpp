// The command line's one mapping of exceptions to exit statuses and messages
// (runtime/cli/exit_status.hpp; docs/spec.md "Command line and files": 0 done, 1 the computation
// failed, 2 bad input or environment; docs/architecture.md "Failures and errors").
#include <gtest/gtest.h>

#include <csignal>
#include <filesystem>
#include <functional>
#include <new>
#include <sstream>
#include <stdexcept>
#include <string>

#include "exit_status.hpp"
#include "flexkane/errors.hpp"
#include "flexkane/interrupt.hpp"
#include "flexkane/scene_io.hpp"

namespace {

using flexkane::cli::exit_status_of_current_exception;

struct Mapped {
  int status;
  std::string message;
};

Mapped map(const std::function<void()>& thrower) {
  std::ostringstream err;
  try {
    thrower();
  } catch (...) {
    const int status = exit_status_of_current_exception("flexkane test: ", err);
    return {status, err.str()};
  }
  ADD_FAILURE() << "nothing was thrown";
  return {-1, ""};
}

struct Unknown {};

TEST(ExitStatus, EachTypedErrorHasItsStatusAndItsMessage) {
  struct Case {
    const char* what;
    std::function<void()> thrower;
    int status;
    std::string message;
  };
  const std::vector<Case> cases = {
      {"InputError (a flag)",
       [] { throw flexkane::InputError("--rtol", 0, "", "expected a number; got 'x'"); }, 2,
       "flexkane test: --rtol: expected a number; got 'x'\n"},
      {"SceneError (file:line and key)",
       [] { throw flexkane::SceneError("p.toml", 3, "beam.L", "expected a positive length"); }, 2,
       "flexkane test: p.toml:3: beam.L: expected a positive length\n"},
      {"InputError without an origin", [] { throw flexkane::InputError("", 0, "", "shard 1 given twice"); },
       2, "flexkane test: shard 1 given twice\n"},
      {"ModelError", [] { throw flexkane::ModelError("loads.f: the kernel set has no term"); }, 2,
       "flexkane test: loads.f: the kernel set has no term\n"},
      {"KernelError", [] { throw flexkane::KernelError("no kernel is shipped for present 9x9"); }, 2,
       "flexkane test: no kernel is shipped for present 9x9\n"},
      {"EnvironmentError",
       [] { throw flexkane::EnvironmentError("cannot write out/history.csv: No space left"); }, 2,
       "flexkane test: cannot write out/history.csv: No space left\n"},
      {"filesystem_error",
       [] {
         throw std::filesystem::filesystem_error("cannot create",
                                                 std::make_error_code(std::errc::permission_denied));
       },
       2, ""},
      {"bad_alloc", [] { throw std::bad_alloc(); }, 2, "flexkane test: out of memory\n"},
      {"Interrupted by SIGINT", [] { throw flexkane::Interrupted(SIGINT, "while building kernels"); },
       128 + SIGINT, ""},
      {"Interrupted by SIGTERM", [] { throw flexkane::Interrupted(SIGTERM, "while building kernels"); },
       128 + SIGTERM, ""},
      {"PreconditionError", [] { throw flexkane::PreconditionError("a state of the wrong size"); }, 1,
       "flexkane test: internal error: a state of the wrong size\n"},
      {"an untyped std::exception", [] { throw std::invalid_argument("untyped"); }, 1,
       "flexkane test: internal error: untyped\n"},
      {"not a std::exception", [] { throw Unknown{}; }, 1,
       "flexkane test: internal error (an exception of unknown type)\n"},
  };
  for (const Case& c : cases) {
    const Mapped m = map(c.thrower);
    EXPECT_EQ(m.status, c.status) << c.what << ": " << m.message;
    if (!c.message.empty()) {
      EXPECT_EQ(m.message, c.message) << c.what;
    }
    EXPECT_EQ(m.message.rfind("flexkane test: ", 0), 0u) << c.what << ": " << m.message;
  }
}

// The order of the handlers matters where the types are related: ModelError is a
// std::invalid_argument, PreconditionError a std::logic_error, the rest std::runtime_errors; each
// must be told apart from the untyped ones it derives from.
TEST(ExitStatus, DerivedTypesAreNotTakenForTheirBases) {
  EXPECT_EQ(map([] { throw std::invalid_argument("x"); }).status, 1);
  EXPECT_EQ(map([] { throw flexkane::ModelError("x"); }).status, 2);
  EXPECT_EQ(map([] { throw std::runtime_error("x"); }).status, 1);
  EXPECT_EQ(map([] { throw flexkane::EnvironmentError("x"); }).status, 2);
  EXPECT_EQ(map([] { throw std::logic_error("x"); }).status, 1);
  // Interrupted's message names the signal.
  EXPECT_NE(map([] { throw flexkane::Interrupted(SIGINT, "while x"); }).message.find("SIGINT"),
            std::string::npos);
}

}  // namespace
