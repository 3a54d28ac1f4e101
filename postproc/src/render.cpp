// Headless VTK rendering of a frame, and the private Xvfb (render.hpp).
#include "gouge/postproc/render.hpp"
#include "gouge/postproc/run.hpp"
#include "gouge/postproc/xdmf.hpp"

#include <vtkActor.h>
#include <vtkActor2D.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCoordinate.h>
#include <vtkDoubleArray.h>
#include <vtkImageData.h>
#include <vtkLookupTable.h>
#include <vtkNew.h>
#include <vtkPNGReader.h>
#include <vtkPNGWriter.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkUnsignedCharArray.h>
#include <vtkWindowToImageFilter.h>

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <set>
#include <thread>

namespace gouge::postproc {
namespace {
bool path_exists(const std::string& p) {
  struct stat st;
  return ::stat(p.c_str(), &st) == 0;
}
} // namespace

namespace {
pid_t g_private_xvfb = -1; ///< the Xvfb this process started, if any
} // namespace

XServer::XServer() {
  const char* d = std::getenv("DISPLAY");
  if (d && *d) return;
  std::string why = "Xvfb could not be started (is the xvfb package installed?)";
  // Start the search at a display number drawn from the process id: a
  // server of a process that has just exited may still be shutting down on
  // a low number, and its exit removes the socket and lock files of that
  // number, which broke a new server started there ("bad X server
  // connection" from VTK in back-to-back test processes).
  const int first = 100 + int((unsigned(getpid()) * 7919u) % 20000u);
  for (int n = first; n < first + 100; ++n) {
    const std::string sock = "/tmp/.X11-unix/X" + std::to_string(n),
                      lock = "/tmp/.X" + std::to_string(n) + "-lock";
    if (path_exists(sock) || path_exists(lock)) continue;
    const std::string disp = ":" + std::to_string(n);
    // Xvfb writes the display number to -displayfd once it accepts connections.
    int ready[2];
    if (pipe(ready) != 0) throw std::runtime_error("cannot create a pipe to start Xvfb");
    const pid_t pid = fork();
    if (pid < 0) throw std::runtime_error("cannot fork to start Xvfb");
    if (pid == 0) {
      prctl(PR_SET_PDEATHSIG, SIGTERM); // never outlive the renderer
      close(ready[0]);
      const int nul = open("/dev/null", O_RDWR);
      if (nul >= 0) {
        dup2(nul, 0);
        dup2(nul, 1);
        dup2(nul, 2);
      }
      const std::string fd = std::to_string(ready[1]);
      execlp("Xvfb", "Xvfb", disp.c_str(), "-screen", "0", "1600x1200x24", "-nolisten", "tcp",
             "-displayfd", fd.c_str(), (char*)nullptr);
      _exit(127);
    }
    close(ready[1]);
    bool up = false, died = false;
    std::string got;
    for (int k = 0; k < 200 && !up && !died; ++k) { // up to 10 s
      pollfd pf{ready[0], POLLIN, 0};
      if (poll(&pf, 1, 50) > 0) {
        char buf[32];
        const ssize_t r = ::read(ready[0], buf, sizeof buf);
        if (r > 0) got.append(buf, std::size_t(r));
      }
      int st = 0;
      if (waitpid(pid, &st, WNOHANG) == pid) {
        died = true;
        if (WIFEXITED(st) && WEXITSTATUS(st) == 127) {
          close(ready[0]);
          throw std::runtime_error("cannot render: no DISPLAY and the Xvfb program was not found "
                                   "(apt-get install xvfb)");
        }
      }
      // Ready when our own child has announced its display (a server that
      // another process started on the same display a moment earlier makes
      // ours exit: Linux abstract sockets are exclusive).
      up = !died && got.find('\n') != std::string::npos && std::atoi(got.c_str()) == n;
    }
    close(ready[0]);
    if (up) {
      pid_ = pid;
      g_private_xvfb = pid;
      display_ = n;
      setenv("DISPLAY", disp.c_str(), 1);
      return;
    }
    if (!died) {
      kill(pid, SIGTERM);
      waitpid(pid, nullptr, 0);
      why = "Xvfb started but did not announce its display within 10 s";
    }
  }
  throw std::runtime_error("cannot render: no DISPLAY and " + why);
}

namespace {
// A round scale-bar length (1, 2 or 5 x 10^k) near `target`.
double nice_length(double target) {
  const double p = std::pow(10.0, std::floor(std::log10(target)));
  for (double m : {5.0, 2.0, 1.0})
    if (m * p <= target) return m * p;
  return p;
}
std::string length_label(double l) {
  char b[32];
  if (l >= 1e-3)
    std::snprintf(b, sizeof b, "%g mm", l * 1e3);
  else
    std::snprintf(b, sizeof b, "%g um", l * 1e6);
  return b;
}
void hsv_rgb(double h, double s, double v, unsigned char rgb[3]) {
  const double c = v * s, hp = std::fmod(h * 6.0, 6.0),
               x = c * (1 - std::fabs(std::fmod(hp, 2.0) - 1));
  double r = 0, g = 0, b = 0;
  if (hp < 1) {
    r = c;
    g = x;
  } else if (hp < 2) {
    r = x;
    g = c;
  } else if (hp < 3) {
    g = c;
    b = x;
  } else if (hp < 4) {
    g = x;
    b = c;
  } else if (hp < 5) {
    r = x;
    b = c;
  } else {
    r = c;
    b = x;
  }
  const double m = v - c;
  rgb[0] = (unsigned char)std::lround(255 * (r + m));
  rgb[1] = (unsigned char)std::lround(255 * (g + m));
  rgb[2] = (unsigned char)std::lround(255 * (b + m));
}
} // namespace

namespace {
void render_here(const FrameMesh& m, const Frame& f, const RenderParams& p,
                 const std::string& png) {
  const std::string field = p.field;
  const double L = p.period;

  // Element geometry, each element compact and (periodic) wrapped by centroid.
  std::vector<double> ex(3 * m.ne), ey(3 * m.ne);
  double gx0 = HUGE_VAL, gx1 = -HUGE_VAL, gy0 = HUGE_VAL, gy1 = -HUGE_VAL;
  for (std::size_t e = 0; e < m.ne; ++e) {
    const int32_t* t = &m.tri[3 * e];
    const double x0 = f.x[t[0]];
    double c = 0;
    for (int q = 0; q < 3; ++q) {
      ex[3 * e + q] = x0 + min_image(f.x[t[q]] - x0, L);
      ey[3 * e + q] = f.y[t[q]];
      c += ex[3 * e + q] / 3;
    }
    const double sh = L > 0 ? wrap(c, L) - c : 0.0;
    for (int q = 0; q < 3; ++q)
      ex[3 * e + q] += sh;
    if (m.particle[e] >= 0)
      for (int q = 0; q < 3; ++q) {
        gx0 = std::min(gx0, ex[3 * e + q]);
        gx1 = std::max(gx1, ex[3 * e + q]);
        gy0 = std::min(gy0, ey[3 * e + q]);
        gy1 = std::max(gy1, ey[3 * e + q]);
      }
  }
  if (!(gx1 > gx0)) { // no grains: the whole mesh
    for (std::size_t i = 0; i < 3 * m.ne; ++i) {
      gx0 = std::min(gx0, ex[i]);
      gx1 = std::max(gx1, ex[i]);
      gy0 = std::min(gy0, ey[i]);
      gy1 = std::max(gy1, ey[i]);
    }
  }
  double vx0 = L > 0 ? 0.0 : gx0, vx1 = L > 0 ? L : gx1;
  if (p.window) {
    if (!(p.x1 > p.x0)) throw InputError("--window x0,x1 needs x1 > x0");
    vx0 = p.x0;
    vx1 = p.x1;
  }
  const double H = p.layer_thickness > 0 ? p.layer_thickness : (gy1 - gy0);
  const double vy0 = gy0 - 0.6 * H, vy1 = gy1 + 0.6 * H;

  // Image size and the visible box (parallel projection fitting the view box).
  int height = p.height;
  if (height <= 0)
    height = std::clamp(int(std::lround(p.width * (vy1 - vy0) / (vx1 - vx0))), 200, 1200);
  const double aspect = double(p.width) / double(height);
  const double w = vx1 - vx0, h = vy1 - vy0;
  const double half_h = 0.5 * std::max(h, w / aspect);
  const double view_w = 2 * half_h * aspect, view_h = 2 * half_h;
  const double lx0 = 0.5 * (vx0 + vx1) - 0.5 * view_w, ly0 = 0.5 * (vy0 + vy1) - 0.5 * view_h;

  // Cells inside the view, each with its own three points.
  vtkNew<vtkPoints> pts;
  vtkNew<vtkCellArray> cells;
  std::vector<std::size_t> keep;
  for (std::size_t e = 0; e < m.ne; ++e) {
    const double* X = &ex[3 * e];
    const double* Y = &ey[3 * e];
    if (std::max({X[0], X[1], X[2]}) < lx0 || std::min({X[0], X[1], X[2]}) > lx0 + view_w) continue;
    if (std::max({Y[0], Y[1], Y[2]}) < ly0 || std::min({Y[0], Y[1], Y[2]}) > ly0 + view_h) continue;
    vtkIdType id[3];
    for (int q = 0; q < 3; ++q)
      id[q] = pts->InsertNextPoint(X[q], Y[q], 0.0);
    cells->InsertNextCell(3, id);
    keep.push_back(e);
  }
  vtkNew<vtkPolyData> poly;
  poly->SetPoints(pts);
  poly->SetPolys(cells);
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputData(poly);
  vtkNew<vtkLookupTable> lut;
  vtkNew<vtkScalarBarActor> bar;
  bool with_bar = false;
  vtkNew<vtkRenderer> ren;

  if (field == "sigma1") {
    // Most compressive principal stress, compression positive, log scale.
    vtkNew<vtkDoubleArray> s;
    s->SetName("sigma_1 (compression)");
    double hi = 0;
    for (std::size_t e : keep)
      hi = std::max(hi, -f.sigma2[e]);
    if (!(hi > 0)) hi = 1;
    const double lo = hi * 1e-3;
    for (std::size_t e : keep)
      s->InsertNextValue(std::max(lo, -f.sigma2[e]));
    poly->GetCellData()->SetScalars(s);
    lut->SetScaleToLog10();
    lut->SetRange(lo, hi);
    lut->SetHueRange(0.667, 0.0);
    lut->Build();
    mapper->SetLookupTable(lut);
    mapper->SetScalarModeToUseCellData();
    mapper->UseLookupTableScalarRangeOn();
    bar->SetTitle("sigma_1, compression [Pa]");
    with_bar = true;
  } else if (field == "velocity") {
    vtkNew<vtkDoubleArray> s;
    s->SetName("|v|");
    double hi = 0;
    for (std::size_t e : keep)
      for (int q = 0; q < 3; ++q) {
        const int32_t n = m.tri[3 * e + q];
        const double v = std::hypot(f.vx[n], f.vy[n]);
        s->InsertNextValue(v);
        hi = std::max(hi, v);
      }
    poly->GetPointData()->SetScalars(s);
    lut->SetRange(0, hi > 0 ? hi : 1);
    lut->SetHueRange(0.667, 0.0);
    lut->Build();
    mapper->SetLookupTable(lut);
    mapper->SetScalarModeToUsePointData();
    mapper->UseLookupTableScalarRangeOn();
    bar->SetTitle("|v| [m/s]");
    with_bar = true;
  } else {
    vtkNew<vtkUnsignedCharArray> c;
    c->SetNumberOfComponents(3);
    c->SetName("colour");
    std::vector<int32_t> chain;
    std::vector<uint8_t> iso;
    if (field == "chains") {
      const ChainAnalysis ca = find_chains(chain_input(m, block_side(m), f), p.chains);
      chain = ca.chain_of;
      for (const auto& ch : ca.chains)
        iso.push_back(ch.isolated);
    }
    for (std::size_t e : keep) {
      unsigned char rgb[3] = {200, 200, 200};
      if (field == "particles") {
        if (m.particle[e] >= 0)
          hsv_rgb(std::fmod(0.618033988749895 * m.particle[e], 1.0), 0.55, 0.95, rgb);
      } else {
        if (m.particle[e] >= 0) {
          rgb[0] = 246;
          rgb[1] = 241;
          rgb[2] = 226;
        } // pale grain
        else {
          rgb[0] = rgb[1] = rgb[2] = 225;
        } // block
        if (!chain.empty() && chain[e] >= 0) {
          if (iso[std::size_t(chain[e])]) {
            rgb[0] = 214;
            rgb[1] = 39;
            rgb[2] = 40;
          } // isolated: red
          else {
            rgb[0] = rgb[1] = rgb[2] = 0;
          }
        }
      }
      c->InsertNextTypedTuple(rgb);
    }
    poly->GetCellData()->SetScalars(c);
    mapper->SetColorModeToDirectScalars();
    mapper->SetScalarModeToUseCellData();
  }
  vtkNew<vtkActor> actor;
  actor->SetMapper(mapper);
  ren->AddActor(actor);
  ren->SetBackground(1, 1, 1);

  // The contact network over the pale grains: each line a quad whose width
  // is proportional to |F_n| over the frame's median |F_n| (3 px at the
  // median, capped at 12 x the median so that one outlier does not cover
  // the picture), dark, or orange where the contact slides. Each line is
  // moved into the cell [0, L) by its grain end and drawn again one period
  // over where it sticks out, as the elements are.
  vtkNew<vtkPolyData> net_poly;
  vtkNew<vtkPolyDataMapper> net_mapper;
  vtkNew<vtkActor> net_actor;
  vtkNew<vtkTextActor> net_label;
  if (field == "contacts") {
    const layout::Network n = frame_network(m, f, L);
    std::vector<double> a;
    for (double v : n.fn)
      if (std::fabs(v) > 0) a.push_back(std::fabs(v));
    double med = 0;
    if (!a.empty()) {
      std::nth_element(a.begin(), a.begin() + long(a.size() / 2), a.end());
      med = a[a.size() / 2];
    }
    const double px = view_w / double(p.width);
    vtkNew<vtkPoints> lp;
    vtkNew<vtkCellArray> lc;
    vtkNew<vtkUnsignedCharArray> col;
    col->SetNumberOfComponents(3);
    std::size_t drawn = 0;
    for (std::size_t l = 0; l < n.lines() && med > 0; ++l) {
      const double r = std::min(12.0, std::fabs(n.fn[l]) / med);
      if (!(r > 0)) continue;
      const int32_t ia = n.line[2 * l], ib = n.line[2 * l + 1];
      double ax = n.point[3 * ia], ay = n.point[3 * ia + 1];
      double bx = n.point[3 * ib], by = n.point[3 * ib + 1];
      if (L > 0) {
        const double sh = wrap(ax, L) - ax;
        ax += sh;
        bx += sh;
      }
      const double dx = bx - ax, dy = by - ay, len = std::hypot(dx, dy);
      if (!(len > 0)) continue;
      const double hw = 0.5 * 3.0 * px * r; // half width [m]
      const double nx = -dy / len * hw, ny = dx / len * hw;
      std::vector<double> shifts{0.0};
      if (L > 0 && std::max(ax, bx) > L) shifts.push_back(-L);
      if (L > 0 && std::min(ax, bx) < 0) shifts.push_back(L);
      const unsigned char rgb[3] = {(unsigned char)(n.sliding[l] ? 235 : 25),
                                    (unsigned char)(n.sliding[l] ? 120 : 25),
                                    (unsigned char)(n.sliding[l] ? 0 : 25)};
      for (double s : shifts) {
        vtkIdType q[4];
        q[0] = lp->InsertNextPoint(ax + s + nx, ay + ny, 0.005);
        q[1] = lp->InsertNextPoint(bx + s + nx, by + ny, 0.005);
        q[2] = lp->InsertNextPoint(bx + s - nx, by - ny, 0.005);
        q[3] = lp->InsertNextPoint(ax + s - nx, ay - ny, 0.005);
        lc->InsertNextCell(4, q);
        col->InsertNextTypedTuple(rgb);
      }
      ++drawn;
    }
    net_poly->SetPoints(lp);
    net_poly->SetPolys(lc);
    net_poly->GetCellData()->SetScalars(col);
    net_mapper->SetInputData(net_poly);
    net_mapper->SetColorModeToDirectScalars();
    net_mapper->SetScalarModeToUseCellData();
    net_actor->SetMapper(net_mapper);
    net_actor->GetProperty()->LightingOff();
    ren->AddActor(net_actor);
    char label[160];
    std::snprintf(label, sizeof label,
                  "%zu contact lines, width ~ |F_n| (median %.3g N/m: 3 px), orange: sliding",
                  drawn, med);
    net_label->SetInput(label);
    net_label->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
    net_label->GetPositionCoordinate()->SetValue(0.01, 0.89);
    net_label->GetTextProperty()->SetColor(0, 0, 0);
    net_label->GetTextProperty()->SetFontSize(14);
    ren->AddActor2D(net_label);
  }

  if (with_bar) {
    bar->SetLookupTable(lut);
    bar->SetOrientationToHorizontal();
    bar->SetNumberOfLabels(4);
    bar->SetPosition(0.62, 0.02);
    bar->SetWidth(0.35);
    bar->SetHeight(0.14);
    bar->GetTitleTextProperty()->SetColor(0, 0, 0);
    bar->GetLabelTextProperty()->SetColor(0, 0, 0);
    bar->GetTitleTextProperty()->SetFontSize(14);
    bar->GetLabelTextProperty()->SetFontSize(12);
    bar->UnconstrainedFontSizeOn();
    bar->SetLabelFormat("%.2g");
    ren->AddActor2D(bar);
  }

  vtkCamera* cam = ren->GetActiveCamera();
  cam->ParallelProjectionOn();
  cam->SetFocalPoint(0.5 * (vx0 + vx1), 0.5 * (vy0 + vy1), 0);
  cam->SetPosition(0.5 * (vx0 + vx1), 0.5 * (vy0 + vy1), 1.0);
  cam->SetViewUp(0, 1, 0);
  cam->SetParallelScale(half_h);
  cam->SetClippingRange(0.1, 10);

  // Scale bar: a black rectangle of a round length at the lower left, in world units.
  const double len = nice_length(0.15 * view_w);
  const double bx = lx0 + 0.03 * view_w, by = ly0 + 0.05 * view_h, bh = 0.012 * view_h;
  vtkNew<vtkPoints> bp;
  bp->InsertNextPoint(bx, by, 0.01);
  bp->InsertNextPoint(bx + len, by, 0.01);
  bp->InsertNextPoint(bx + len, by + bh, 0.01);
  bp->InsertNextPoint(bx, by + bh, 0.01);
  vtkNew<vtkCellArray> bc;
  vtkIdType quad[4] = {0, 1, 2, 3};
  bc->InsertNextCell(4, quad);
  vtkNew<vtkPolyData> bpoly;
  bpoly->SetPoints(bp);
  bpoly->SetPolys(bc);
  vtkNew<vtkPolyDataMapper> bm;
  bm->SetInputData(bpoly);
  vtkNew<vtkActor> ba;
  ba->SetMapper(bm);
  ba->GetProperty()->SetColor(0, 0, 0);
  ba->GetProperty()->LightingOff();
  ren->AddActor(ba);
  vtkNew<vtkTextActor> bt;
  bt->SetInput(length_label(len).c_str());
  bt->GetPositionCoordinate()->SetCoordinateSystemToWorld();
  bt->GetPositionCoordinate()->SetValue(bx, by + 2 * bh, 0.01);
  bt->GetTextProperty()->SetColor(0, 0, 0);
  bt->GetTextProperty()->SetFontSize(16);
  ren->AddActor2D(bt);
  vtkNew<vtkTextActor> title;
  if (!p.title.empty()) {
    title->SetInput(p.title.c_str());
    title->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
    title->GetPositionCoordinate()->SetValue(0.01, 0.93);
    title->GetTextProperty()->SetColor(0, 0, 0);
    title->GetTextProperty()->SetFontSize(16);
    ren->AddActor2D(title);
  }
  actor->GetProperty()->LightingOff();

  vtkNew<vtkRenderWindow> win;
  win->SetOffScreenRendering(1);
  win->SetSize(p.width, height);
  win->AddRenderer(ren);
  win->Render();
  vtkNew<vtkWindowToImageFilter> grab;
  grab->SetInput(win);
  grab->ReadFrontBufferOff();
  grab->Update();
  vtkNew<vtkPNGWriter> pw;
  pw->SetFileName(png.c_str());
  pw->SetInputConnection(grab->GetOutputPort());
  pw->Write();
  if (pw->GetErrorCode() != 0 || !path_exists(png))
    throw std::runtime_error("cannot write '" + png + "' (is the directory writable?)");
}
} // namespace

// VTK 9.1 aborts the whole process when its X connection fails ("bad X server
// connection"), which we have seen intermittently under load even after
// our Xvfb had announced its display and accepted a test client. So each image is drawn
// in a child process: an abort there costs one attempt, not the analysis. The
// child writes PNG.tmp, renamed here on success, so that a killed attempt
// leaves no PNG that looks complete. After a crash the private Xvfb is
// replaced and the image retried, three attempts in all.
void render_frame(const FrameMesh& m, const Frame& f, const RenderParams& p,
                  const std::string& png) {
  const std::string field = p.field;
  if (field != "sigma1" && field != "chains" && field != "particles" && field != "velocity" &&
      field != "contacts")
    throw InputError("unknown field '" + field +
                     "' (choose sigma1, chains, particles, velocity or contacts)");
  const std::string tmp = png + ".tmp";
  std::string why;
  for (int attempt = 0; attempt < 3; ++attempt) {
    if (attempt > 0) {
      // Replace the private server (a no-op when DISPLAY came from the user).
      if (g_private_xvfb > 0) {
        kill(g_private_xvfb, SIGTERM);
        waitpid(g_private_xvfb, nullptr, 0);
        g_private_xvfb = -1;
        unsetenv("DISPLAY");
        static std::vector<std::unique_ptr<XServer>> spare;
        spare.push_back(std::make_unique<XServer>());
      }
    }
    int msg[2];
    if (pipe(msg) != 0) throw std::runtime_error("cannot create a pipe to render '" + png + "'");
    std::fflush(nullptr);
    const pid_t pid = fork();
    if (pid < 0) throw std::runtime_error("cannot fork to render '" + png + "'");
    if (pid == 0) {
      close(msg[0]);
      int code = 0;
      std::string err;
      try {
        render_here(m, f, p, tmp);
      } catch (const std::exception& e) {
        err = e.what();
        code = 3;
      }
      if (!err.empty()) {
        const ssize_t w = ::write(msg[1], err.data(), err.size());
        (void)w;
      }
      _exit(code); // no atexit handlers: the parent's HDF5 files are not ours to flush
    }
    close(msg[1]);
    std::string err;
    char buf[512];
    ssize_t r;
    while ((r = ::read(msg[0], buf, sizeof buf)) > 0)
      err.append(buf, std::size_t(r));
    close(msg[0]);
    int st = 0;
    waitpid(pid, &st, 0);
    if (WIFEXITED(st) && WEXITSTATUS(st) == 0 && path_exists(tmp)) {
      if (std::rename(tmp.c_str(), png.c_str()) != 0)
        throw std::runtime_error("cannot write '" + png + "' (is the directory writable?)");
      return;
    }
    std::remove(tmp.c_str());
    if (WIFEXITED(st) && WEXITSTATUS(st) == 3) throw std::runtime_error(err);
    why = WIFSIGNALED(st) ? "the renderer died with signal " + std::to_string(WTERMSIG(st))
                          : "the renderer exited with status " + std::to_string(WEXITSTATUS(st));
  }
  throw std::runtime_error("cannot render '" + png + "': " + why +
                           " three times (VTK lost its X connection; is Xvfb working?)");
}

ImageStats image_stats(const std::string& png) {
  ImageStats s;
  if (!path_exists(png)) throw InputError("no image '" + png + "'");
  vtkNew<vtkPNGReader> r;
  r->SetFileName(png.c_str());
  r->Update();
  vtkImageData* im = r->GetOutput();
  int dims[3];
  im->GetDimensions(dims);
  s.width = dims[0];
  s.height = dims[1];
  const int nc = im->GetNumberOfScalarComponents();
  if (nc < 3 || im->GetScalarType() != VTK_UNSIGNED_CHAR) return s;
  const auto* px = static_cast<const unsigned char*>(im->GetScalarPointer());
  std::set<uint32_t> seen;
  std::size_t dark = 0;
  const std::size_t n = std::size_t(dims[0]) * std::size_t(dims[1]);
  for (std::size_t i = 0; i < n; ++i) {
    const unsigned char* q = px + i * std::size_t(nc);
    if (seen.size() < 4096) seen.insert(uint32_t(q[0]) << 16 | uint32_t(q[1]) << 8 | q[2]);
    if (q[0] < 64 && q[1] < 64 && q[2] < 64) ++dark;
  }
  s.colours = seen.size();
  s.dark_fraction = n ? double(dark) / double(n) : 0.0;
  return s;
}

} // namespace gouge::postproc
