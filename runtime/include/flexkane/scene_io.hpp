// Reading scenes from TOML (toml++). Bad input never half-loads: a SceneError names the
// file, the key (with its line) and what was expected.
#pragma once

#include <stdexcept>
#include <string>

#include "flexkane/scene.hpp"

namespace flexkane {

struct SceneError : std::runtime_error {
  SceneError(const std::string& file, int line, const std::string& key, const std::string& what);
  std::string file, key;
  int line;
};

Scene load_scene(const std::string& path);
Scene parse_scene(const std::string& toml_text, const std::string& name_for_messages);

// Checks physical sense (positive properties, loads on the beam, mode counts, integrator
// settings); throws SceneError. load_scene calls it; call it again after overriding fields.
void validate_scene(const Scene& scene);

}  // namespace flexkane
