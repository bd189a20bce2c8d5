// The unit of a scene load's magnitude, spelled once for every file, message and label that
// names it (linear models' inputs, steady states' messages, the plot's loads.csv header).
#pragma once

#include "flexkane/scene.hpp"

namespace flexkane {

inline const char* load_unit(Load::Kind kind) {
  switch (kind) {
    case Load::Kind::torque:
      return "N m";
    case Load::Kind::force:
      return "N";
    case Load::Kind::distributed:
      return "N/m";
  }
  return "N";
}

}  // namespace flexkane
