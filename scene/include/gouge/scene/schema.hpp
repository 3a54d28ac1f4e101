// The parameter declarations, as data: what `gouge check --list` prints and
// docs/scene-format.md is checked against.
#pragma once

#include <string>
#include <vector>

namespace gouge::scene {

struct ParamInfo {
  std::string
      key; ///< dotted TOML key, e.g. "geometry.layer_length"; "body[].radius" for table arrays
  std::string type;  ///< real | integer | boolean | string | [real, real] | ...
  std::string unit;  ///< SI unit, "-" for dimensionless
  std::string def;   ///< default, as TOML text ("required" if none)
  std::string range; ///< allowed values, e.g. "(0, 1]" or "flat | sawtooth"
  std::string help;
  std::string kinds; ///< "gouge", "bodies" or "gouge, bodies"
};

/// Every declared parameter, in declaration order.
std::vector<ParamInfo> parameters();

} // namespace gouge::scene
