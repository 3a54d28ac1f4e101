// postproc is a placeholder until the analysis issue; see postproc/README.md.
namespace gouge::postproc {
int version() { return 0; }
} // namespace gouge::postproc
