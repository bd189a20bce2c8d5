// `--modes auto` / `--method auto` for every front (the command line, Python): the selection
// of mode_selection.hpp, its summary records and the lines that say what it chose.
#include <utility>

#include "flexkane/mode_selection.hpp"
#include "flexkane/run.hpp"

namespace flexkane {

ChosenModel choose_model(Scene& scene, const ModelChoice& c, const SimulateOptions& options) {
  ChosenModel out;
  if (c.method) {
    MethodSelection ms = select_method(scene, c.tol, options, c.choose_treatment, c.choose_stepper);
    out.records["method_selection"] = method_selection_record(ms);
    out.interrupted_run = std::move(ms.interrupted_run);
    if (out.interrupted_run) {
      out.lines.push_back("--method auto: " + ms.why);
      return out;
    }
    out.lines.push_back("--method auto chose " + ms.why + "; " + to_string(ms.stepper.stepper) + " (" +
                        ms.stepper.why + ")");
    out.chosen_run = std::move(ms.chosen_run);
  }
  if (c.modes) {
    // The stepper is chosen too (unless given), for the search as well.
    ModeSelection sel = select_modes(scene, c.tol, options, c.choose_treatment, c.choose_stepper);
    out.records["mode_selection"] = mode_selection_record(sel);
    out.interrupted_run = std::move(sel.interrupted_run);
    if (out.interrupted_run) {
      out.lines.push_back("--modes auto: " + (sel.modes.interrupted        ? sel.modes.why
                                              : sel.fixed_step.interrupted ? sel.fixed_step.why
                                                                           : sel.treatment.why));
      return out;
    }
    out.lines.push_back("--modes auto chose " + std::to_string(sel.modes.stretch) + " stretch + " +
                        std::to_string(sel.modes.bending) + " bending modes: " + sel.modes.why);
    out.lines.push_back("--modes auto chose the " + to_string(scene.stretch_treatment) +
                        " stretch treatment (" + sel.treatment.why + ") and " +
                        to_string(sel.stepper.stepper) + " (" + sel.stepper.why + ")");
    out.chosen_run = std::move(sel.chosen_run);
  }
  return out;
}

RunResult run_chosen(const Scene& scene, ChosenModel&& chosen, const SimulateOptions& options) {
  RunResult r = chosen.interrupted_run ? std::move(*chosen.interrupted_run)
                : chosen.chosen_run    ? std::move(*chosen.chosen_run)
                                       : run(scene, options);
  r.choice = std::move(chosen.records);
  return r;
}

}  // namespace flexkane
