#include "exit_status.hpp"

#include <filesystem>
#include <new>
#include <ostream>
#include <stdexcept>

#include "flexkane/errors.hpp"
#include "flexkane/interrupt.hpp"
#ifdef FLEXKANE_HAVE_GENERATOR
#include "flexkane/generator/errors.hpp"
#endif

namespace flexkane::cli {

int exit_status_of_current_exception(const std::string& prefix, std::ostream& err) {
  try {
    throw;
  } catch (const InputError& e) {  // the scene reader's and the flags' checks
    err << prefix << e.what() << "\n";
    return kBadInput;
  } catch (const ModelError& e) {  // bad input found deep down, when the model is built
    err << prefix << e.what() << "\n";
    return kBadInput;
  } catch (const KernelError& e) {  // a kernel set that does not fit, or cannot be made here
    err << prefix << e.what() << "\n";
    return kBadInput;
  } catch (const EnvironmentError& e) {  // a file that cannot be written, gnuplot, a part not built
    err << prefix << e.what() << "\n";
    return kBadInput;
#ifdef FLEXKANE_HAVE_GENERATOR
  } catch (const gen::SpecError& e) {  // a model the generator does not make (mode counts, a variation)
    err << prefix << e.what() << "\n";
    return kBadInput;
  } catch (const gen::EmitError& e) {  // the kernel set's files could not be written
    err << prefix << e.what() << "\n";
    return kBadInput;
#endif  // the generator's other errors (a structure it cannot reduce) are its bugs: internal error
  } catch (const std::filesystem::filesystem_error& e) {  // I/O by its nature: the paths are in it
    err << prefix << e.what() << "\n";
    return kBadInput;
  } catch (const std::bad_alloc&) {
    err << prefix << "out of memory\n";
    return kBadInput;
  } catch (const Interrupted& e) {  // a stop request where nothing computed can be kept
    err << prefix << e.what() << "\n";
    return 128 + e.signal;
  } catch (const PreconditionError& e) {  // flexkane's own bug, not the input
    err << prefix << "internal error: " << e.what() << "\n";
    return kFailed;
  } catch (const std::exception& e) {  // every error flexkane throws is typed: this one is a bug too
    err << prefix << "internal error: " << e.what() << "\n";
    return kFailed;
  } catch (...) {
    err << prefix << "internal error (an exception of unknown type)\n";
    return kFailed;
  }
}

}  // namespace flexkane::cli
