// The run directory's HDF5 layout, version 2: every file name, dataset path,
// attribute name, unit, description and shape rule in one place. The solver
// writes through these names, postproc reads through them, and
// docs/output-format.md documents them (a unit test checks that the three
// agree: tests/postproc/test_layout_unit.cpp). No dataset path is spelled anywhere else.
//
// Shape rules name the extents: `samples` (rows of the extendible time
// series), `sensors` (top/bottom sensor pairs), `farfield`, `bodies`,
// `nodes`, `elements` (triangles), `frames`, `contacts` (touching pairs of
// one frame). Arrays are row-major; a trailing 2 or 3 is the interleaved
// component axis ((x, y) or (xx, yy, xy)), so XDMF and numpy read them as
// they are.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

namespace gouge::layout {

/// Root attribute `layout_version` of both files. Version 1 is the layout
/// before this attribute existed (separate x / y / vx / vy / stress_*
/// datasets, no body roles); readers refuse it and ask for a rerun.
inline constexpr int32_t kVersion = 2;

inline constexpr const char* kSensorsFile = "sensors.h5";
inline constexpr const char* kFramesFile = "frames.h5";

/// Root attributes. `complete` (int32) is 0 from the first flush and 1 only
/// after a run ended well; `layout_version` (int32); `scene` (string: the
/// resolved scene TOML); `dt`, `dt_stable` [s]; `solver` (string);
/// `shear_start_time` [s] (sensors.h5; -1 if the shear stage never began).
/// Every dataset carries the string attributes `units` and `description`.
namespace attr {
inline constexpr const char* layout_version = "layout_version";
inline constexpr const char* complete = "complete";
inline constexpr const char* scene = "scene";
inline constexpr const char* dt = "dt";
inline constexpr const char* dt_stable = "dt_stable";
inline constexpr const char* solver = "solver";
inline constexpr const char* shear_start_time = "shear_start_time";
inline constexpr const char* units = "units";
inline constexpr const char* description = "description";
/// On /mesh/body_role: the meaning of its codes, as text.
inline constexpr const char* role_codes = "codes";
} // namespace attr

/// One dataset: its path (absolute, or relative to a frame group for the
/// per-frame ones), SI units ("1" for dimensionless, "index" for indices,
/// "" for strings), a description, and its shape rule.
struct Dataset {
  const char* path;
  const char* units;
  const char* description;
  const char* shape;
};

/// What a body is to the analyses; stored per body in /mesh/body_role.
enum class BodyRole : int32_t { grain = 0, upper_block = 1, lower_block = 2, other = 3 };
inline constexpr int32_t kNumRoles = 4;
inline constexpr const char* role_name(int32_t r) {
  return r == 0 ? "grain" : r == 1 ? "upper_block" : r == 2 ? "lower_block" : "other";
}
inline constexpr const char* kRoleCodes = "0 grain, 1 upper_block, 2 lower_block, 3 other";

// ---- sensors.h5: extendible time series, one row per sample --------------
namespace sensors {
inline constexpr Dataset time{"/time", "s", "simulated time of the sample", "(samples,)"};
inline constexpr Dataset stage{"/stage", "1", "run stage: 0 consolidation, 1 shear", "(samples,)"};
inline constexpr Dataset kinetic{"/energy/kinetic", "J/m",
                                 "kinetic energy per unit out-of-plane thickness", "(samples,)"};
inline constexpr Dataset elastic{"/energy/elastic", "J/m", "elastic strain energy of the triangles",
                                 "(samples,)"};
inline constexpr Dataset contact{"/energy/contact", "J/m", "contact potential energy",
                                 "(samples,)"};
inline constexpr Dataset boundary_work{
    "/energy/boundary_work", "J/m",
    "initial mechanical energy plus the work of every constraint and external force since t = 0",
    "(samples,)"};
inline constexpr Dataset damping_dissipated{
    "/energy/damping_dissipated", "J/m", "energy dissipated by damping since t = 0", "(samples,)"};
inline constexpr Dataset friction_dissipated{"/energy/friction_dissipated", "J/m",
                                             "energy dissipated by contact friction since t = 0",
                                             "(samples,)"};
// Gouge scenes only.
inline constexpr Dataset friction{
    "/friction", "1", "apparent friction: mean of friction_upper and friction_lower", "(samples,)"};
inline constexpr Dataset friction_upper{
    "/friction_upper", "1", "-F_x / F_y of the force the gouge exerts on the upper block",
    "(samples,)"};
inline constexpr Dataset friction_lower{
    "/friction_lower", "1", "-F_x / F_y of the force the gouge exerts on the lower block",
    "(samples,)"};
inline constexpr Dataset shear_force{
    "/shear_force", "N/m",
    "shear force carried by the layer, (F_x,lower - F_x,upper) / 2, per unit thickness",
    "(samples,)"};
inline constexpr Dataset normal_force{
    "/normal_force", "N/m",
    "normal force carried by the layer, (F_y,upper - F_y,lower) / 2, per unit thickness",
    "(samples,)"};
inline constexpr Dataset top_vx{"/sensors/top/vx", "m/s",
                                "x velocity of each sensor node on the upper block's face",
                                "(samples, sensors)"};
inline constexpr Dataset top_vy{"/sensors/top/vy", "m/s",
                                "y velocity of each sensor node on the upper block's face",
                                "(samples, sensors)"};
inline constexpr Dataset top_x{"/sensors/top/x", "m",
                               "x of each upper sensor node (wrapped into [0, L) when periodic)",
                               "(samples, sensors)"};
inline constexpr Dataset bottom_vx{"/sensors/bottom/vx", "m/s",
                                   "x velocity of each sensor node on the lower block's face",
                                   "(samples, sensors)"};
inline constexpr Dataset bottom_vy{"/sensors/bottom/vy", "m/s",
                                   "y velocity of each sensor node on the lower block's face",
                                   "(samples, sensors)"};
inline constexpr Dataset bottom_x{"/sensors/bottom/x", "m",
                                  "x of each lower sensor node (wrapped into [0, L) when periodic)",
                                  "(samples, sensors)"};
inline constexpr Dataset farfield_vx{"/farfield/vx", "m/s",
                                     "x velocity of each far-field sensor node, scene order",
                                     "(samples, farfield)"};
inline constexpr Dataset farfield_vy{"/farfield/vy", "m/s",
                                     "y velocity of each far-field sensor node, scene order",
                                     "(samples, farfield)"};
inline constexpr Dataset layer_thickness{
    "/layer_thickness", "m", "mean y of the top sensors minus mean y of the bottom sensors",
    "(samples,)"};
inline constexpr Dataset load_displacement{
    "/load_edge/displacement", "m", "mean y displacement of the load-edge nodes", "(samples,)"};
inline constexpr Dataset load_velocity{"/load_edge/velocity", "m/s",
                                       "rigid y velocity of the load edge", "(samples,)"};
// Gouge scenes: what each block receives from the gouge, for the far-field
// prediction (representation theorem; docs/farfield.md). Face nodes are the
// masters of the mesh node sets face_upper / face_lower, in the sets' order (by x).
inline constexpr Dataset face_upper_fx{
    "/face/upper/fx", "N/m",
    "x contact force of the grains on each upper-face node, mean over the steps since the last "
    "sample (0 in the first row)",
    "(samples, face_upper)"};
inline constexpr Dataset face_upper_fy{
    "/face/upper/fy", "N/m",
    "y contact force of the grains on each upper-face node, mean over the steps since the last "
    "sample (0 in the first row)",
    "(samples, face_upper)"};
inline constexpr Dataset face_upper_ux{"/face/upper/ux", "m",
                                       "x displacement x - x0 of each upper-face node",
                                       "(samples, face_upper)"};
inline constexpr Dataset face_upper_uy{"/face/upper/uy", "m",
                                       "y displacement y - y0 of each upper-face node",
                                       "(samples, face_upper)"};
inline constexpr Dataset face_lower_fx{
    "/face/lower/fx", "N/m",
    "x contact force of the grains on each lower-face node, mean over the steps since the last "
    "sample (0 in the first row)",
    "(samples, face_lower)"};
inline constexpr Dataset face_lower_fy{
    "/face/lower/fy", "N/m",
    "y contact force of the grains on each lower-face node, mean over the steps since the last "
    "sample (0 in the first row)",
    "(samples, face_lower)"};
inline constexpr Dataset face_lower_ux{"/face/lower/ux", "m",
                                       "x displacement x - x0 of each lower-face node",
                                       "(samples, face_lower)"};
inline constexpr Dataset face_lower_uy{"/face/lower/uy", "m",
                                       "y displacement y - y0 of each lower-face node",
                                       "(samples, face_lower)"};
inline constexpr Dataset anchor_drive_x{
    "/face/drive_x", "m",
    "x displacement of the drive: the truncated drive edge's anchor, else the mean of the drive "
    "edge's nodes",
    "(samples,)"};
inline constexpr Dataset anchor_load_y{
    "/face/load_y", "m",
    "y displacement of the load: the truncated load edge's anchor (the load body), else the mean "
    "of the load edge's nodes",
    "(samples,)"};

// Body scenes (kind "bodies") only: mass-weighted centroid of each body.
inline constexpr Dataset body_x{"/bodies/x", "m", "x of each body's centre of mass",
                                "(samples, bodies)"};
inline constexpr Dataset body_y{"/bodies/y", "m", "y of each body's centre of mass",
                                "(samples, bodies)"};
inline constexpr Dataset body_vx{"/bodies/vx", "m/s", "x velocity of each body's centre of mass",
                                 "(samples, bodies)"};
inline constexpr Dataset body_vy{"/bodies/vy", "m/s", "y velocity of each body's centre of mass",
                                 "(samples, bodies)"};

// Dimension scales (HDF5 H5DS) of the sensor tables' second axis; /time is
// the scale of every series' first axis. Written once, after the first
// sample, with the NAME attribute set to the dataset's name, so that xarray
// (h5netcdf, netCDF4) and HDFView label the axes time, sensor, ...
inline constexpr Dataset sensor_index{
    "/sensor", "index",
    "index n of each top / bottom sensor pair: the scale of the (samples, sensors) tables",
    "(sensors,)"};
inline constexpr Dataset farfield_index{
    "/farfield_point", "index",
    "index of each far-field sensor node, scene order: the scale of the (samples, farfield) tables",
    "(farfield,)"};
inline constexpr Dataset body_index{
    "/body", "index",
    "index of each body (a row of /mesh/body_name in frames.h5): the scale of the (samples, "
    "bodies) tables",
    "(bodies,)"};
inline constexpr Dataset face_upper_node{
    "/face/upper_node", "index",
    "mesh node id of each upper-face node: the scale of the (samples, face_upper) tables",
    "(face_upper,)"};
inline constexpr Dataset face_lower_node{
    "/face/lower_node", "index",
    "mesh node id of each lower-face node: the scale of the (samples, face_lower) tables",
    "(face_lower,)"};
inline constexpr const Dataset* scales[] = {&sensor_index, &farfield_index, &body_index,
                                            &face_upper_node, &face_lower_node};

inline constexpr const Dataset* all[] = {&time,
                                         &stage,
                                         &kinetic,
                                         &elastic,
                                         &contact,
                                         &boundary_work,
                                         &damping_dissipated,
                                         &friction_dissipated,
                                         &friction,
                                         &friction_upper,
                                         &friction_lower,
                                         &shear_force,
                                         &normal_force,
                                         &top_vx,
                                         &top_vy,
                                         &top_x,
                                         &bottom_vx,
                                         &bottom_vy,
                                         &bottom_x,
                                         &farfield_vx,
                                         &farfield_vy,
                                         &layer_thickness,
                                         &load_displacement,
                                         &load_velocity,
                                         &face_upper_fx,
                                         &face_upper_fy,
                                         &face_upper_ux,
                                         &face_upper_uy,
                                         &face_lower_fx,
                                         &face_lower_fy,
                                         &face_lower_ux,
                                         &face_lower_uy,
                                         &anchor_drive_x,
                                         &anchor_load_y,
                                         &body_x,
                                         &body_y,
                                         &body_vx,
                                         &body_vy};
} // namespace sensors

// ---- frames.h5: the mesh once, then one group per frame -------------------
namespace frames {
inline constexpr Dataset tri{"/mesh/tri", "index",
                             "node indices of each triangle, counter-clockwise", "(elements, 3)"};
inline constexpr Dataset body{"/mesh/body", "index",
                              "body of each triangle: a row of /mesh/body_name and /mesh/body_role",
                              "(elements,)"};
inline constexpr Dataset particle{"/mesh/particle", "index",
                                  "grain (disk) of each triangle, -1 for a triangle of no grain",
                                  "(elements,)"};
inline constexpr Dataset reference_position{
    "/mesh/reference_position", "m", "reference (undeformed) x, y of each node", "(nodes, 2)"};
inline constexpr Dataset body_name{"/mesh/body_name", "",
                                   "name of each body (fixed-length strings)", "(bodies,)"};
inline constexpr Dataset body_role{"/mesh/body_role", "1",
                                   "role of each body: 0 grain, 1 upper_block, 2 lower_block, "
                                   "3 other (the attribute `codes` says the same)",
                                   "(bodies,)"};
inline constexpr Dataset frame_time{"/frame_time", "s", "simulated time of each frame",
                                    "(frames,)"};
/// The group of frame k (0-based, in write order): /frames/000000, ...
inline constexpr const char* kFrameGroupFormat = "/frames/%06ld";
inline std::string frame_group(long k) {
  char g[32];
  std::snprintf(g, sizeof g, kFrameGroupFormat, k);
  return g;
}
// Per-frame datasets, relative to the frame's group.
inline constexpr Dataset position{"position", "m", "current x, y of each node", "(nodes, 2)"};
inline constexpr Dataset velocity{"velocity", "m/s", "velocity (vx, vy) of each node",
                                  "(nodes, 2)"};
inline constexpr Dataset stress{"stress", "Pa",
                                "Cauchy stress (xx, yy, xy) of each triangle, tension positive",
                                "(elements, 3)"};
inline constexpr Dataset sigma1{
    "sigma1", "Pa", "larger in-plane principal Cauchy stress of each triangle", "(elements,)"};
inline constexpr Dataset sigma2{
    "sigma2", "Pa", "smaller (most compressive) in-plane principal Cauchy stress of each triangle",
    "(elements,)"};
inline constexpr Dataset contact_pair{
    "contacts/pair", "index", "the two triangles of each touching triangle pair", "(contacts, 2)"};
inline constexpr Dataset contact_normal_force{
    "contacts/normal_force", "N/m",
    "normal force of each pair (law grain: its share of its grain contact's), per unit thickness",
    "(contacts,)"};
inline constexpr Dataset contact_tangential_force{
    "contacts/tangential_force", "N/m",
    "tangential (friction) force of each pair (law grain: its share), per unit thickness",
    "(contacts,)"};
inline constexpr Dataset contact_normal{
    "contacts/normal", "1",
    "unit normal (nx, ny) of each pair (law grain: its grain contact's), from the pair's second "
    "triangle towards its first",
    "(contacts, 2)"};
inline constexpr Dataset contact_sliding{
    "contacts/sliding", "1",
    "1 if the pair (law grain: its grain contact) is at the Coulomb limit, else 0", "(contacts,)"};

// Grain-level contacts: one record per contact as the contact law sees it
// (law "grain": a connected set of touching triangle pairs of two bodies;
// law "pair": each touching pair).
inline constexpr Dataset grain_bodies{"grain_contacts/bodies", "index",
                                      "the two bodies of each contact (a side, b side)",
                                      "(grain_contacts, 2)"};
inline constexpr Dataset grain_particles{
    "grain_contacts/particles", "index",
    "the two particles (grains) of each contact, -1 for a body not split into particles",
    "(grain_contacts, 2)"};
inline constexpr Dataset grain_point{"grain_contacts/point", "m",
                                     "contact point (x, y): the force-weighted mean of its pairs'",
                                     "(grain_contacts, 2)"};
inline constexpr Dataset grain_normal{
    "grain_contacts/normal", "1",
    "unit normal (nx, ny), from the b body towards the a body (the resultant of the pairs' "
    "potential forces)",
    "(grain_contacts, 2)"};
inline constexpr Dataset grain_normal_force{
    "grain_contacts/normal_force", "N/m",
    "normal force (potential + damping) of each contact, per unit thickness", "(grain_contacts,)"};
inline constexpr Dataset grain_tangential_force{
    "grain_contacts/tangential_force", "N/m",
    "tangential (friction) force along (-ny, nx) on the a body, per unit thickness",
    "(grain_contacts,)"};
inline constexpr Dataset grain_sliding{"grain_contacts/sliding", "1",
                                       "1 if the contact is at the Coulomb limit, else 0",
                                       "(grain_contacts,)"};
inline constexpr Dataset grain_pairs{"grain_contacts/pairs", "1",
                                     "number of touching triangle pairs in each contact",
                                     "(grain_contacts,)"};

// Additive per-frame datasets for XDMF readers (ParaView, meshio), which
// need a plain array per attribute: the node vectors as 3-vectors with z = 0,
// and the contact network as points and line cells. The network's points are
// the particle centroids (rows 0 .. particles-1, in particle order), then one
// point per grain-block contact (the contact point, at the image nearest the
// grain) and two per contact whose grains are apart by a period (each half
// ends half way to the other grain's nearest image); every line copies its
// contact's values, because XDMF has no indexed attribute.
inline constexpr Dataset displacement3{
    "displacement3", "m",
    "displacement (ux, uy, 0) of each node from its reference position, a 3-vector for XDMF",
    "(nodes, 3)"};
inline constexpr Dataset velocity3{
    "velocity3", "m/s", "velocity (vx, vy, 0) of each node, a 3-vector for XDMF", "(nodes, 3)"};
inline constexpr Dataset net_point{
    "network/point", "m",
    "points (x, y, 0) of the contact network: the particle centroids (rows 0 .. particles-1), "
    "then the block ends and split ends of its lines",
    "(network_points, 3)"};
inline constexpr Dataset net_line{"network/line", "index",
                                  "the two points of each line, the first a particle centroid",
                                  "(lines, 2)"};
inline constexpr Dataset net_contact{"network/contact", "index",
                                     "row of grain_contacts/ that each line draws", "(lines,)"};
inline constexpr Dataset net_normal_force{"network/normal_force", "N/m",
                                          "normal force of the line's contact, per unit thickness",
                                          "(lines,)"};
inline constexpr Dataset net_tangential_force{
    "network/tangential_force", "N/m",
    "tangential (friction) force of the line's contact, per unit thickness", "(lines,)"};
inline constexpr Dataset net_sliding{
    "network/sliding", "1", "1 if the line's contact is at the Coulomb limit, else 0", "(lines,)"};

inline constexpr const Dataset* mesh_all[] = {
    &tri, &body, &particle, &reference_position, &body_name, &body_role, &frame_time};
inline constexpr const Dataset* frame_all[] = {&position,
                                               &velocity,
                                               &stress,
                                               &sigma1,
                                               &sigma2,
                                               &contact_pair,
                                               &contact_normal_force,
                                               &contact_tangential_force,
                                               &contact_normal,
                                               &contact_sliding,
                                               &grain_bodies,
                                               &grain_particles,
                                               &grain_point,
                                               &grain_normal,
                                               &grain_normal_force,
                                               &grain_tangential_force,
                                               &grain_sliding,
                                               &grain_pairs,
                                               &displacement3,
                                               &velocity3,
                                               &net_point,
                                               &net_line,
                                               &net_contact,
                                               &net_normal_force,
                                               &net_tangential_force,
                                               &net_sliding};
/// The datasets above that XDMF needs and layout-2 files written before
/// them lack (`gouge export --xdmf` writes them into kXdmfSideFile).
inline constexpr const Dataset* xdmf_all[] = {
    &displacement3,        &velocity3,  &net_point, &net_line, &net_contact, &net_normal_force,
    &net_tangential_force, &net_sliding};
} // namespace frames

/// The XDMF files beside frames.h5 (ParaView, meshio's TimeSeriesReader), and
/// the HDF5 file `gouge export --xdmf` writes for a run whose frames.h5 lacks
/// the XDMF datasets (frames::xdmf_all).
inline constexpr const char* kFramesXdmf = "frames.xmf";
inline constexpr const char* kContactsXdmf = "contacts.xmf";
inline constexpr const char* kXdmfSideFile = "xdmf.h5";

/// DIR/analysis/chains.h5, written by `gouge analyze` beside its tables: per
/// analysed frame k, group /frames/NNNNNN (as in frames.h5) with the stress
/// chains of that frame, for frames.xmf and contacts.xmf to show.
namespace chains_h5 {
inline constexpr const char* kFile = "analysis/chains.h5";
inline constexpr Dataset chain{
    "chain", "index",
    "stress chain of each triangle (largest first), -1 below the threshold or not a grain",
    "(elements,)"};
inline constexpr Dataset isolated{
    "isolated", "1",
    "1 if the triangle's chain is isolated (spans the layer in one strand), else 0", "(elements,)"};
inline constexpr Dataset network_chain{
    "network_chain", "index",
    "stress chain each line of network/ belongs to (both its grains hold triangles of it; a "
    "grain-block line: a block-touching chain of its grain), -1 for none",
    "(lines,)"};
inline constexpr const Dataset* all[] = {&chain, &isolated, &network_chain};
} // namespace chains_h5

/// Path of a per-frame dataset in frame k.
inline std::string in_frame(long k, const Dataset& d) {
  return frames::frame_group(k) + "/" + d.path;
}

} // namespace gouge::layout
