// Fuzz target: scene validation. Any TOML text must give a Scene or a
// SceneError; any other exception, a crash or a sanitizer report is a defect.
// An accepted scene must also survive its own echo: the solver writes
// resolved_toml into every output file and postproc parses it back, so it
// has to parse again, to the same resolved text.
#include "fuzz_common.hpp"

#include "gouge/scene/scene.hpp"

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using gouge::fuzz::require;
  const std::string text(reinterpret_cast<const char*>(data), size);
  gouge::scene::Scene s;
  try {
    s = gouge::scene::parse(text, "fuzz.toml");
  } catch (const gouge::scene::SceneError&) {
    return 0; // bad input, reported as such
  }
  std::string again;
  try {
    again = gouge::scene::parse(s.resolved_toml, "resolved").resolved_toml;
  } catch (const gouge::scene::SceneError& e) {
    require(false, std::string("the resolved scene does not parse again: ") + e.what());
  }
  require(again == s.resolved_toml, "the resolved scene changes when parsed again");
  return 0;
}
