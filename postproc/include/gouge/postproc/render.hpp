// Headless VTK images of a frame: maximum compressive stress on a log scale,
// the stress-chain fabric (paper Fig. 6b), grains by id (Fig. 1), velocity.
// Debian's VTK 9.1 renders only through X11/GLX, so without DISPLAY an
// XServer starts a private Xvfb for the life of the process.
#pragma once

#include "gouge/postproc/chains.hpp"
#include "gouge/postproc/io.hpp"

#include <string>

namespace gouge::postproc {

/// Makes sure DISPLAY names a working X server. If DISPLAY is unset or empty,
/// starts `Xvfb :N -screen 0 1600x1200x24 -nolisten tcp -displayfd FD` on a
/// free N (searched from a number drawn from the process id), waits until it
/// announces N on FD and sets DISPLAY. The server lives until the process
/// exits (PR_SET_PDEATHSIG), so later renders reuse it. Throws
/// std::runtime_error if no server could be started.
class XServer {
public:
  XServer();
  // The server is left running until the process exits (PR_SET_PDEATHSIG ends
  // it then), and DISPLAY stays set so that later renders reuse it. Killing it
  // in the destructor raced with VTK, whose render windows may still talk to the display
  // while they are torn down: under load, tests aborted with a broken X
  // connection.
  ~XServer() = default;
  XServer(const XServer&) = delete;
  XServer& operator=(const XServer&) = delete;
  bool started() const { return pid_ > 0; }
  int display() const { return display_; }

private:
  int pid_ = -1, display_ = -1;
};

struct RenderParams {
  std::string field = "sigma1"; ///< sigma1 | chains | particles | velocity | contacts
  int width = 1600, height = 0; ///< [px]; height 0 = from the view's aspect (200 to 1200 px)
  bool window = false;          ///< zoom on x in [x0, x1] [m]
  double x0 = 0, x1 = 0;
  double period = 0;          ///< L [m]: elements are wrapped into [0, L) for drawing
  ChainParams chains;         ///< field = chains: threshold, H, period
  double layer_thickness = 0; ///< H [m]: sets the vertical extent (gouge +- H); 0 = from the mesh
  std::string title;          ///< drawn top-left when not empty
};

/// Renders one frame into a PNG. Needs an X display (see XServer). Throws
/// InputError for an unknown field, std::runtime_error if VTK fails.
void render_frame(const FrameMesh& m, const Frame& f, const RenderParams& p,
                  const std::string& png);

/// Size and colour count of a PNG (for tests and sanity checks).
struct ImageStats {
  int width = 0, height = 0;
  std::size_t colours = 0;  ///< distinct RGB values (counted up to 4096)
  double dark_fraction = 0; ///< share of pixels with all channels < 64
};
ImageStats image_stats(const std::string& png);

} // namespace gouge::postproc
