# cmake -DLIST=<file of paths> -DROOT=<source dir> -DTOOLS=<versions> -DOUT=<file.cpp> -P GeneratorSourceHash.cmake
#
# The generator's identity: SHA-256 over the relative path and content of every file that decides
# what it emits (generator/, templates/, model_id/, the ABI header), and the versions of GiNaC and
# CLN. `flexkane-gen --version` reports it and the kernel cache key carries it, so a changed
# derivation never reuses kernels compiled from an older one (issue 13).
file(READ ${LIST} files)
string(STRIP "${files}" files)
string(REPLACE "\n" ";" files "${files}")
list(SORT files)
set(text "${TOOLS}\n")
foreach(f IN LISTS files)
  file(SHA256 ${f} digest)
  file(RELATIVE_PATH rel ${ROOT} ${f})
  string(APPEND text "${rel} ${digest}\n")
endforeach()
string(SHA256 hash "${text}")
string(SUBSTRING ${hash} 0 16 short)
file(WRITE ${OUT} "// GENERATED FILE - DO NOT EDIT (cmake/GeneratorSourceHash.cmake): the generator's source hash.
namespace flexkane::gen {
extern const char* const kGeneratorSourceHash;
const char* const kGeneratorSourceHash = \"${short}\";
}  // namespace flexkane::gen
")
