// Internal: the typed declaration tables behind scene/src/schema.cpp.
#pragma once

#include "gouge/scene/scene.hpp"
#include "gouge/scene/schema.hpp"

#include <array>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include <toml++/toml.h>

namespace gouge::scene::detail {

/// Where a value came from, for messages: "scene.toml:12: geometry.layer_length".
struct Where {
  std::string file;
  long line = 0;
  std::string key;
  std::string text() const;
};

std::string type_name(const toml::node& n);
/// The candidate nearest to `word`, or "" when none is near enough.
std::string closest(const std::string& word, const std::vector<std::string>& candidates);
/// `s` as a TOML basic string, quotes included, with \, " and every control
/// character escaped, so that the resolved scene parses back to `s`.
std::string toml_quote(const std::string& s);
/// `s` as a TOML key: bare when it may be, else quoted.
std::string toml_key(const std::string& s);

template <class Obj> struct Field {
  ParamInfo info;
  std::function<void(Obj&)> set_default;
  std::function<void(Obj&, const toml::node&, const Where&)> read;
  std::function<std::string(Obj&)> show;
};

template <class Obj> struct Table {
  std::vector<Field<Obj>> fields;

  void real(std::string key, std::string unit, double def, double lo, bool lo_open, double hi,
            bool hi_open, std::string help, std::function<double&(Obj&)> ref);
  void integer(std::string key, std::string unit, int64_t def, int64_t lo, int64_t hi,
               std::string help, std::function<void(Obj&, int64_t)> set,
               std::function<int64_t(Obj&)> get);
  void boolean(std::string key, bool def, std::string help, std::function<bool&(Obj&)> ref);
  void choice(std::string key, const std::string& def, const std::vector<std::string>& choices,
              std::string help, std::function<std::string&(Obj&)> ref);
  void text(std::string key, const std::string& def, std::string help,
            std::function<std::string&(Obj&)> ref);
  void vec2(std::string key, std::string unit, std::array<double, 2> def, std::string help,
            std::function<std::array<double, 2>&(Obj&)> ref);
  void points(std::string key, std::string unit, std::string help,
              std::function<std::vector<std::array<double, 2>>&(Obj&)> ref);
  void flags2(std::string key, std::array<bool, 2> def, std::string help,
              std::function<std::array<bool, 2>&(Obj&)> ref);
  void int2(std::string key, std::array<int, 2> def, int lo, int hi, std::string help,
            std::function<std::array<int, 2>&(Obj&)> ref);

  const Field<Obj>* find(const std::string& key) const;
  std::vector<std::string> keys() const;
};

const Table<Scene>& scene_table();
const Table<Material>& material_table();
const Table<BodySpec>& body_table();
const Table<Load>& load_table();
const std::map<std::string, Material>& gouge_material_defaults();

} // namespace gouge::scene::detail
