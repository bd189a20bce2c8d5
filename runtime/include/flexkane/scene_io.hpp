// Reading scenes from TOML (toml++). Bad input never half-loads: a SceneError names the
// file, the key (with its line) and what was expected; a value given by a flag is read and
// checked the same way, and the error names the flag.
#pragma once

#include <cstdint>
#include <string>
#include <variant>
#include <vector>

#include "flexkane/errors.hpp"
#include "flexkane/scene.hpp"

namespace flexkane {

// A bad scene value: an InputError whose origin is the scene file (or the flag that set it).
struct SceneError : InputError {
  SceneError(const std::string& file, int line, const std::string& key, const std::string& what);
  std::string file;  // the origin: the scene file, or the flag
};

// A value for one of the scene's keys given outside the file (a command-line flag, a Python
// keyword): it replaces the file's value and is read with the same checks (type, finiteness,
// range, integers without wrapping); messages about it name `origin`.
struct SceneOverride {
  std::string key;     // "integrator.rtol", "model.bending", ...
  std::string origin;  // "--rtol"
  std::variant<std::int64_t, double, bool, std::string> value;
};

// Scene files larger than this are refused unread (a scene is a few kB of TOML).
constexpr long kMaxSceneBytes = 1L << 20;

Scene load_scene(const std::string& path, const std::vector<SceneOverride>& overrides = {});
Scene parse_scene(const std::string& toml_text, const std::string& name_for_messages,
                  const std::vector<SceneOverride>& overrides = {});

// Checks physical sense (positive properties, loads on the beam, mode counts, integrator
// settings, the history's size); throws SceneError naming the key, or the flag that set it.
// load_scene calls it; call it again after overriding fields in code.
void validate_scene(const Scene& scene);

}  // namespace flexkane
