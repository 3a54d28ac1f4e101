// Checkpoints: DIR/checkpoint.h5, the whole solver State in global-id order
// with what is needed to continue the run's files, and the identity of the
// scene, the mesh and the build it belongs to.
//
// A run restored from a checkpoint continues to the same bits as the run that
// wrote it: the State is everything that changes in time (state.hpp), the
// Model is rebuilt from the same scene and mesh, and the caches derived from
// both (per-pair law constants, the element -> pair adjacency) are rebuilt by
// Solver::restore_state. The file is written beside its final name, fsynced
// and renamed, so a kill at any moment leaves either the previous checkpoint
// or the new one, never a torn one.
#pragma once

#include "gouge/solver/output.hpp"
#include "gouge/solver/state.hpp"

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace gouge::solver {

class Solver;

/// Every field of the State, in one place: f(name, field) for each, in a
/// fixed order. A field added to State is one line here; save, load, the
/// byte-for-byte comparison of the tests and the checkpoint's content hash
/// all walk this list. Works on a const or a mutable State.
template <class S, class F> void visit_state(S& s, F&& f) {
  // nodes
  f("nodes/x", s.x);
  f("nodes/y", s.y);
  f("nodes/vx", s.vx);
  f("nodes/vy", s.vy);
  f("nodes/fx", s.fx);
  f("nodes/fy", s.fy);
  f("nodes/fext_x", s.fext_x);
  f("nodes/fext_y", s.fext_y);
  f("nodes/pvx", s.pvx);
  f("nodes/pvy", s.pvy);
  // time and stage
  f("time/t", s.t);
  f("time/nstep", s.nstep);
  f("time/stage", s.stage);
  f("time/load_v", s.load_v);
  f("time/mass_damping", s.mass_damping);
  f("time/local_damping", s.local_damping);
  f("time/drive_v", s.drive_v);
  f("time/shear_t0", s.shear_t0);
  // contacts: the list, its history and the last evaluation's outputs (the
  // frames and the energy book read them before the next evaluation)
  f("contacts/a", s.contacts.a);
  f("contacts/b", s.contacts.b);
  f("contacts/shift", s.contacts.shift);
  f("contacts/history_size", s.contacts.history_size);
  f("contacts/hist", s.contacts.hist);
  f("contacts/fn", s.contacts.fn);
  f("contacts/ft", s.contacts.ft);
  f("contacts/nx", s.contacts.nx);
  f("contacts/ny", s.contacts.ny);
  f("contacts/fd", s.contacts.fd);
  f("contacts/vn", s.contacts.vn);
  f("contacts/vt", s.contacts.vt);
  f("contacts/ds", s.contacts.ds);
  f("contacts/w", s.contacts.w);
  f("contacts/touch", s.contacts.touch);
  f("contacts/slide", s.contacts.slide);
  f("contacts/force", s.contacts.force);
  // grain contacts (law "grain"): the springs and their last outputs
  f("grains/part_a", s.grains.part_a);
  f("grains/part_b", s.grains.part_b);
  f("grains/shift", s.grains.shift);
  f("grains/ft", s.grains.ft);
  f("grains/kt", s.grains.kt);
  f("grains/px", s.grains.px);
  f("grains/py", s.grains.py);
  f("grains/start", s.grains.start);
  f("grains/pairs", s.grains.pairs);
  f("grains/fn", s.grains.fn);
  f("grains/fd", s.grains.fd);
  f("grains/nx", s.grains.nx);
  f("grains/ny", s.grains.ny);
  f("grains/kn", s.grains.kn);
  f("grains/vn", s.grains.vn);
  f("grains/vt", s.grains.vt);
  f("grains/slide", s.grains.slide);
  f("grains/capped", s.grains.capped);
  f("contacts/rebuilds", s.rebuilds);
  f("contacts/skin_acc", s.skin_acc);
  // truncated-block edges (boundary.hpp): the anchors and the radiated energy
  f("absorbing/drive_x", s.absorbing.drive_x);
  f("absorbing/load_y", s.absorbing.load_y);
  f("absorbing/radiated", s.absorbing.radiated);
  // face forces summed since the last sample (sensors.h5 /face)
  f("face/fsum", s.face_fsum);
  f("face/steps", s.face_steps);
  // energy book
  f("book/boundary", s.book.boundary);
  f("book/boundary_abs", s.book.boundary_abs);
  f("book/damping", s.book.damping);
  f("book/friction", s.book.friction);
  f("book/initial", s.book.initial);
  f("book/contact0", s.book.contact0);
  // output schedule and stage criterion
  f("schedule/next_sample", s.schedule.next_sample);
  f("schedule/next_frame", s.schedule.next_frame);
  f("schedule/nsamples", s.schedule.nsamples);
  f("schedule/last_fn", s.schedule.last_fn);
  f("schedule/started", s.schedule.started);
  f("schedule/sampled_step", s.schedule.sampled_step);
}

/// FNV-1a 64 over bytes, incrementally (the constants of mesh::fnv1a64, so
/// that a string hashes the same either way).
struct Fnv1a {
  uint64_t h = 14695981039346656037ull;
  void add(const void* p, std::size_t n) {
    const unsigned char* c = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i) {
      h ^= c[i];
      h *= 1099511628211ull;
    }
  }
};

/// FNV-1a 64 of every State field's bytes in visit order (sizes included).
uint64_t state_hash(const State& s);
/// The first field in which two States differ byte for byte ("" when none):
/// its name, and for arrays the first index and both values.
std::string state_difference(const State& a, const State& b);

/// Identity of what a checkpoint belongs to.
struct Identity {
  std::string scene;      ///< resolved scene lines that shape the trajectory
  std::string scene_hash; ///< FNV-1a 64 of `scene`, 16 hex digits
  std::string mesh_hash;  ///< FNV-1a 64 of the mesh's nodes, triangles, bodies, grains
  std::string build;      ///< gouge version, compiler, optimisation and SIMD path
};

/// The identity of the solver's scene and mesh and of this build.
Identity identity_of(const Solver& sv);
/// This build: "gouge VERSION; COMPILER; flags" (the macros that change the
/// floating-point code: optimisation, fast-math, the SIMD extensions enabled).
std::string build_identity();
/// The resolved scene text without the keys that do not change the
/// trajectory (output.flush_interval, output.checkpoint_interval,
/// run.threads, run.duration: a longer duration continues the same run).
std::string trajectory_scene(const std::string& resolved_toml);

/// What a checkpoint file holds.
struct Checkpoint {
  Identity id;
  State state;
  OutputMark out;
};

/// A checkpoint that cannot be read (damaged, truncated, not a checkpoint):
/// exit 1 in `gouge run --resume`, nothing overwritten.
struct CheckpointDamaged : std::runtime_error {
  using std::runtime_error::runtime_error;
};
/// A checkpoint of another scene, mesh or build: exit 2, nothing overwritten.
struct CheckpointMismatch : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

inline constexpr const char* kCheckpointFile = "checkpoint.h5";
/// Version of the checkpoint file's own layout (root attribute `format`).
/// 2: the state gained face/fsum and face/steps (the far-field face record).
inline constexpr int32_t kCheckpointFormat = 2;

/// Writes `path` atomically: `path`.tmp, fsync, rename, fsync of the
/// directory. Throws std::runtime_error naming the path on failure (the
/// previous checkpoint is then left as it was).
void write_checkpoint(const std::string& path, const Identity& id, const State& s,
                      const OutputMark& out);
/// Reads `path`; throws CheckpointDamaged when it does not open, lacks a
/// field, has arrays of inconsistent sizes or fails its content hash.
Checkpoint read_checkpoint(const std::string& path);
/// Empty when `c` belongs to `now`, else what differs (scene key by key,
/// mesh, build), for the exit-2 message.
std::string identity_mismatch(const Identity& c, const Identity& now);

/// How far the run in a directory got, from its files (gouge status).
struct RunStatus {
  bool sensors = false, frames = false; ///< present and readable
  int complete = -1;                    ///< sensors.h5 root attribute; -1 = absent
  long samples = 0, frame_count = 0;
  double last_time = -1;        ///< last sample's time [s]
  double shear_start = -1;      ///< sensors.h5 shear_start_time [s]; -1 = absent or never
  bool checkpoint = false;      ///< checkpoint.h5 present
  std::string checkpoint_error; ///< why it does not read ("" = it reads)
  long ck_step = 0, ck_samples = 0, ck_frames = 0;
  double ck_time = 0;
  int ck_stage = 0;
  std::string ck_build, ck_scene_hash;
  bool build_matches = false;
  std::string outputs_error; ///< why the files do not continue from it ("" = they do)
  bool resumable() const {
    return checkpoint && checkpoint_error.empty() && build_matches && outputs_error.empty();
  }
};
RunStatus run_status(const std::string& dir);

} // namespace gouge::solver
