// The report's title and what was run: the methods, their settings as the scenes give them.
#include "section.hpp"

namespace flexkane::paper {
namespace {

void write_introduction(PaperContext& ctx) {
  const Scene s = problem1_scene(ctx, 2);
  Document& doc = ctx.document();
  doc.heading(1, "Seo & Yoo (2002) reproduced with flexkane");
  const std::string fe_scheme =
      s.fe.scheme == FeScheme::generalized_alpha
          ? "generalized-alpha with rho_inf = " + fmt(s.fe.rho_infinity) + (s.fe.rho_infinity == 1 ? ", i.e. no numerical damping" : "")
          : to_string(s.fe.scheme) + " time integration";
  doc.paragraph(std::string("Every number on this page was measured by `flexkane paper") + (ctx.quick() ? " --quick" : "") +
                "` in the run that wrote it. Methods: the present method (Kane derivation of Seo & Yoo with " +
                std::to_string(s.stretch) + " stretch + " + std::to_string(s.bending) +
                " bending cantilever modes, generated kernels, GSL " + to_string(s.integrator.stepper) +
                "), the classical linear method (u1 = s), and our nonlinear FE reference (planar ANCF cable elements, " +
                fe_scheme + "). Lateral deflection is u2(L) in the left-end frame A (FE: (r(L) - r(0)) . a2(0)). The "
                "runs' histories and summaries are in runs/, each figure's data in the CSV beside it.");
}

}  // namespace
FLEXKANE_PAPER_SECTION(10, "introduction", write_introduction);
}  // namespace flexkane::paper
