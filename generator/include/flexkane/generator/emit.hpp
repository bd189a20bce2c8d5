// Emitting a model's kernel set: derive, generate code, fill the template, write.
#pragma once

#include <ginac/ginac.h>

#include <map>
#include <string>
#include <vector>

#include "flexkane/model_id.hpp"

namespace flexkane::gen {

struct EmittedKernelSet;
// The header of a kernel set, fk_<model>.h beside fk_<model>.cpp: the source's do-not-edit lines
// (generator, model, hash, how to regenerate) and the declarations a program that links the set
// needs: fk_<model>_info() (the whole set, for flexkane::SimulateOptions::model or a loop of your
// own) and every kernel of FK_KERNEL_TABLE as fk_<model>_<kernel>. A function of the source's
// text, so it is as deterministic as the source.
std::string kernel_set_header(const EmittedKernelSet& set);
// "fk_present_2x3.h" for "fk_present_2x3.cpp".
std::string header_file_name(const EmittedKernelSet& set);

struct EmittedKernelSet {
  std::string directory;  // e.g. "present_2x3", relative to the output root
  std::string file_name;  // e.g. "fk_present_2x3.cpp"
  std::string text;       // the whole source file
  std::map<std::string, int> flops;  // adds and multiplies per kernel
  int n_params = 0, n_constants = 0;
  int n_scaled_constants = 0;  // constants computed as a rational multiple of another
  double derive_seconds = 0, emit_seconds = 0;
  std::string modal_summary;  // a field model's modal form (issue 11): its term counts
};

// How the code is printed. The defaults are the generator's policy: the shipped and on-demand
// kernels use them, so that the model identity decides the bytes; other values are for
// measuring the policy (bench/, tests).
struct EmitOptions {
  // Matrices of at least this many entries (rows x columns) become loops over constant arrays
  // (see LoopPolicy in codegen.hpp); 0: straight-line code only. 16 measured fastest from 1x2 to
  // 10x20 (docs/kernel_bench.md): the 1x2 and 0x1 sets keep some straight-line code, 2x3 and up
  // print every matrix of their bending and stretch coordinates as loops.
  int min_loop_block_entries = 16;
};

// Derives the model and returns the emitted source (nothing written).
EmittedKernelSet emit_kernel_set(const ModelId& spec, const EmitOptions& options = {});

// Writes the kernel set into out_dir (created if missing), atomically per file.
// Returns the path of the written source. Throws EmitError naming the path.
std::string write_kernel_set(const EmittedKernelSet& set, const std::string& out_dir);

// What a template is filled with: {{name}} placeholders from `scalars`; sections
// {{#list}}...{{/list}} repeated for each item of `lists[list]`, whose placeholders are looked
// up in the item first.
struct TemplateValues {
  std::map<std::string, std::string> scalars;
  std::map<std::string, std::vector<std::map<std::string, std::string>>> lists;
};
// Throws EmitError on a placeholder without a value or a section without its list or end.
std::string fill_template(const std::string& tmpl, const TemplateValues& values);

// The kernel template, embedded at build time from templates/kernel.cpp.in.
const std::string& kernel_template();

// What every kernel set's source says of itself, for both emitters (emit.cpp, field_emit.cpp):
// the do-not-edit header (generator version, model, `after_loads` -- ".\n", or a field set's
// ";\n" and its rules --, the hash, how to regenerate; no timestamp, no path) and fk_model_info's
// names and sizes, as template values.
// The ABI's kernel table (flexkane/kernel_abi.h, FK_KERNEL_TABLE) as both emitters read it: a
// kernel set is one function per row, its fk_model_info members in the rows' order.
struct KernelRow {
  int id;
  const char* name;
  const char* parameters;  // "(const double* q, const double* c, double* M)"
  const char* description;
};
const std::vector<KernelRow>& kernel_rows();
// The names in a parameter list: "(double t, const double* q)" -> t, q.
std::vector<std::string> parameter_names(const std::string& list);
// A row's template values: name, description, parameters, arguments ("(t, q, u, loads, c, f)"),
// rows and cols (numbers for n coordinates and n_constants constants), and its pattern's value.
std::map<std::string, std::string> kernel_row_values(const KernelRow& row, int n, int n_constants,
                                                     const std::string& pattern_value);
// A combined kernel's parts: the single kernels whose outputs it writes side by side, each from
// its first column on (kernel_abi.h); empty for a single kernel.
std::vector<std::pair<int, int>> combined_kernel_parts(int kernel, int n);

std::string do_not_edit_header(const ModelId& spec, const std::string& after_loads, const std::string& hash);
void set_model_names(TemplateValues& values, const std::vector<GiNaC::ex>& coordinates,
                     const std::vector<GiNaC::ex>& speeds, const std::vector<GiNaC::ex>& loads);
void set_model_sizes(TemplateValues& values, const ModelId& spec, const std::string& model, const std::string& hash,
                     int n_loads, int n_params, int n_constants);

}  // namespace flexkane::gen
