// flexkane-gen: the generator on its own (the build and the runtime's on-demand kernels
// call it; `flexkane generate` runs the same code).
#include <CLI/CLI.hpp>
#include <iostream>

#include "flexkane/generator/emit.hpp"
#include "flexkane/generator/errors.hpp"

int main(int argc, char** argv) {
  CLI::App app{"flexkane-gen: derive the Seo-Yoo beam by Kane's method and emit C++ kernels"};
  std::string variant = "present", loads = "all", out;
  int stretch = 2, bending = 3;
  bool quiet = false, version = false;
  app.add_option("--variant", variant, "present | present-sym | classical");
  app.add_option("--stretch", stretch, "stretch modes mu1 >= 0");
  app.add_option("--bending", bending, "bending modes mu2 >= 1");
  app.add_option("--loads", loads, "load terms: comma-separated T, Ra, Rn, or all, none");
  app.add_option("--out", out, "output directory (the kernel goes directly into it)");
  app.add_flag("--version", version, "print the generator version");
  app.add_flag("--quiet", quiet, "print nothing on success");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (version) {
    std::cout << "flexkane generator " << flexkane::gen::kGeneratorVersion << "\n";
    return 0;
  }
  if (out.empty()) {
    std::cerr << "flexkane-gen: --out DIR is required\n";
    return 2;
  }
  try {
    const std::string report = flexkane::gen::generate(variant, stretch, bending, loads, out);
    if (!quiet) std::cout << report << "\n";
  } catch (const flexkane::gen::SpecError& e) {
    std::cerr << "flexkane-gen: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "flexkane-gen: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
