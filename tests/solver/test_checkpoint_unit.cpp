// Checkpoints (checkpoint.hpp): the whole State saved, restored and compared
// byte for byte; a restored solver steps to the same bits as the original;
// damage is detected; the identity names what differs.
#include "gouge/mesh/build.hpp"
#include "gouge/mesh/provenance.hpp"
#include "gouge/scene/scene.hpp"
#include "gouge/solver/checkpoint.hpp"
#include "gouge/solver/solver.hpp"

#include <catch2/catch.hpp>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

using namespace gouge;
namespace fs = std::filesystem;

namespace {
// tiny.toml's cell with a 0.1 ms consolidation (the checkpoint tests' scene):
// shear begins after about 6800 steps.
struct Tiny {
  scene::Scene s;
  mesh::Built b;
  Tiny()
      : s(scene::load(std::string(GOUGE_SOURCE_DIR) + "/tests/cli/resume.toml")),
        b(mesh::build_mesh(s)) {}
};
// Number of State fields visit_state lists, and how many hold no data.
std::size_t field_count(const solver::State& s, std::size_t* empty = nullptr) {
  std::size_t n = 0, e = 0;
  solver::visit_state(s, [&](const char*, const auto& v) {
    ++n;
    if constexpr (std::is_class_v<std::decay_t<decltype(v)>>) e += v.empty();
  });
  if (empty) *empty = e;
  return n;
}
} // namespace

TEST_CASE("checkpoint: the whole State is saved and restored byte for byte, and the restored "
          "solver steps to the same bits",
          "[checkpoint]") {
  Tiny T;
  const fs::path dir = fs::path(GOUGE_BINARY_DIR) / "test_out" / "checkpoint_unit";
  fs::create_directories(dir);
  const std::string path = (dir / "checkpoint.h5").string();
  solver::Solver a(T.b.mesh, T.s);
  // Into a state where every field is live: contacts touching, history,
  // the book accumulating, the schedule started.
  solver::RunOptions o;
  o.progress = false;
  o.max_steps = 8000;
  a.run(o);
  CHECK(a.state().stage == 1);
  std::size_t empty = 0;
  const std::size_t nfields = field_count(a.state(), &empty);
  CHECK(nfields > 40);
  CHECK(empty == 0);
  bool touching = false;
  for (uint8_t t : a.state().contacts.touch)
    touching = touching || t;
  REQUIRE(touching);

  solver::OutputMark mark;
  mark.frames = 7;
  mark.shear_start = 1.25e-3;
  mark.sensors = {{"/time", 12, 0x1234}, {"/sensors/top/vx", 12, 0xfedcba9876543210ull}};
  mark.frames_series = {{"/frame_time", 7, 42}};
  const solver::Identity id = solver::identity_of(a);
  solver::write_checkpoint(path, id, a.state(), mark);
  CHECK_FALSE(fs::exists(path + ".tmp"));

  const solver::Checkpoint c = solver::read_checkpoint(path);
  CHECK(solver::state_difference(a.state(), c.state) == "");
  CHECK(solver::state_hash(a.state()) == solver::state_hash(c.state));
  CHECK(solver::identity_mismatch(c.id, id) == "");
  CHECK(c.out.frames == 7);
  CHECK(c.out.shear_start == 1.25e-3);
  REQUIRE(c.out.sensors.size() == 2);
  CHECK(c.out.sensors[1].path == "/sensors/top/vx");
  CHECK(c.out.sensors[1].rows == 12);
  CHECK(c.out.sensors[1].hash == 0xfedcba9876543210ull);
  REQUIRE(c.out.frames_series.size() == 1);
  CHECK(c.out.frames_series[0].hash == 42);

  // A fresh solver on the same scene and mesh, restored, then both run on:
  // every field of the State agrees byte for byte after 2000 more steps.
  solver::Solver b(T.b.mesh, T.s);
  CHECK(solver::state_difference(a.state(), b.state()) != "");
  b.restore_state(c.state);
  CHECK(solver::state_difference(a.state(), b.state()) == "");
  solver::RunOptions more = o;
  more.max_steps = 2000;
  a.run(more);
  b.run(more);
  INFO(solver::state_difference(a.state(), b.state()));
  CHECK(solver::state_difference(a.state(), b.state()) == "");
  // The book read through energies() (not through visit_state): a field the
  // list forgot would show here as a different accumulated term.
  const solver::Energies ea = a.energies(), eb = b.energies();
  CHECK(std::memcmp(&ea, &eb, sizeof ea) == 0);
  CHECK(a.nstep() == 10000);
}

TEST_CASE("checkpoint: visit_state lists every field of State (sizes add up to sizeof(State) "
          "less padding)",
          "[checkpoint]") {
  // A field missing from visit_state would be neither saved nor compared.
  // The sizes of the visited members (ContactList, the book and the schedule
  // are visited member by member) add up to sizeof(State) less padding, and
  // padding is at most 7 bytes after each member narrower than 8 bytes: a
  // forgotten double, long or vector breaks the bound.
  solver::State s;
  std::size_t visited = 0, narrow = 0;
  solver::visit_state(s, [&](const char*, const auto& v) {
    visited += sizeof(v);
    narrow += sizeof(v) < 8;
  });
  INFO("sizeof(State) " << sizeof(solver::State) << ", visited " << visited << ", narrow fields "
                        << narrow);
  CHECK(visited <= sizeof(solver::State));
  CHECK(sizeof(solver::State) - visited <= 7 * narrow);
}

TEST_CASE("checkpoint: a damaged file is refused as damaged, another scene or mesh is named",
          "[checkpoint]") {
  Tiny T;
  const fs::path dir = fs::path(GOUGE_BINARY_DIR) / "test_out" / "checkpoint_damage";
  fs::create_directories(dir);
  const std::string path = (dir / "checkpoint.h5").string();
  solver::Solver a(T.b.mesh, T.s);
  solver::RunOptions o;
  o.progress = false;
  o.max_steps = 500;
  a.run(o);
  solver::write_checkpoint(path, solver::identity_of(a), a.state(), {});
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  REQUIRE(bytes.size() > 1000);
  // Each byte of the node positions' data flipped in turn would be slow;
  // the x array's bytes are found by value and one of them flipped.
  const double x0 = a.state().x[0];
  const std::string needle(reinterpret_cast<const char*>(&x0), sizeof x0);
  const std::size_t at = bytes.find(needle);
  REQUIRE(at != std::string::npos);
  std::string bad = bytes;
  bad[at + 3] ^= 0x10;
  const std::string bad_path = (dir / "bad.h5").string();
  {
    std::ofstream out(bad_path, std::ios::binary);
    out << bad;
  }
  CHECK_THROWS_AS(solver::read_checkpoint(bad_path), solver::CheckpointDamaged);
  CHECK_THROWS_WITH(solver::read_checkpoint(bad_path), Catch::Contains("content hash"));
  {
    std::ofstream out(bad_path, std::ios::binary);
    out << bytes.substr(0, bytes.size() / 2);
  }
  CHECK_THROWS_AS(solver::read_checkpoint(bad_path), solver::CheckpointDamaged);
  CHECK_THROWS_AS(solver::read_checkpoint((dir / "absent.h5").string()), solver::CheckpointDamaged);

  // Identity: a trajectory key is named, a key that does not shape the
  // trajectory (run.duration, output.checkpoint_interval) is not part of it.
  auto replaced = [&](const std::string& from, const std::string& to) {
    std::string t = T.s.resolved_toml;
    const std::size_t p = t.find(from);
    REQUIRE(p != std::string::npos);
    return t.replace(p, from.size(), to);
  };
  const solver::Identity now = solver::identity_of(a);
  solver::Identity other = now;
  other.scene = solver::trajectory_scene(replaced("friction_grain = 0.3", "friction_grain = 0.6"));
  other.scene_hash = mesh::hash_hex(mesh::fnv1a64(other.scene));
  CHECK_THAT(solver::identity_mismatch(now, other),
             Catch::Contains("contact.friction_grain changed: 0.3 -> 0.6"));
  // (the line's value is doubled by a leading digit: 20000 -> 720000)
  const std::string longer = replaced("checkpoint_interval = ", "checkpoint_interval = 7");
  CHECK(longer != T.s.resolved_toml);
  CHECK(solver::trajectory_scene(longer) == solver::trajectory_scene(T.s.resolved_toml));
  CHECK(solver::trajectory_scene(replaced("\nduration = ", "\nduration = 1")) ==
        solver::trajectory_scene(T.s.resolved_toml));
  CHECK(solver::trajectory_scene(replaced("\ndt_safety = ", "\ndt_safety = 0.1")) !=
        solver::trajectory_scene(T.s.resolved_toml));
  // A checkpoint of an older build kept solver.parallel_min in its scene
  // (unfiltered here, as it wrote it): another value does not refuse it.
  other = now;
  other.scene = replaced("parallel_min = ", "parallel_min = 1");
  REQUIRE(other.scene.find("parallel_min = 1") != std::string::npos);
  other.scene_hash = mesh::hash_hex(mesh::fnv1a64(other.scene));
  CHECK(other.scene_hash != now.scene_hash);
  CHECK(solver::identity_mismatch(other, now).empty());
  other = now;
  other.mesh_hash = "0000000000000000";
  CHECK_THAT(solver::identity_mismatch(now, other), Catch::Contains("the mesh differs"));

  // A State for another mesh is refused by restore_state.
  solver::State wrong = a.state();
  wrong.x.pop_back();
  solver::Solver b(T.b.mesh, T.s);
  CHECK_THROWS_AS(b.restore_state(wrong), std::invalid_argument);
  // The incremental hash is mesh::fnv1a64 on the same bytes.
  solver::Fnv1a h;
  const std::string text = "gouge checkpoint";
  h.add(text.data(), text.size());
  CHECK(h.h == mesh::fnv1a64(text));
}
