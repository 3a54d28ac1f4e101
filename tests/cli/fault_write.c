/* fault_write.so: a disk that fills up, for tests (LD_PRELOAD).
 *
 * As root, permissions do not stop writes and a small tmpfs may not be
 * mountable, so the full disk is simulated in the process instead: every
 * write to a file under $GOUGE_FAULT_DIR counts its bytes, and once the
 * process has written $GOUGE_FAULT_WRITE_BYTES bytes there, writes come back
 * short and then fail with ENOSPC, as on a real full disk. Writes anywhere
 * else (stderr, pipes, /tmp) pass untouched, so messages still get out.
 *
 * Intercepted: write, pwrite, pwrite64, writev, pwritev (libstdc++'s
 * ofstream, HDF5's sec2 driver, VTK's XML writers and Python call these
 * through the PLT) and fwrite (libpng, under VTK's PNG writer: glibc's stdio
 * reaches the kernel through its internal __write, which is not seen, so
 * FILE* writes are cut at fwrite, which then returns a short count).
 *
 * Kill mode, for the checkpoint tests (resume.sh): with GOUGE_FAULT_KILL=1
 * the process SIGKILLs itself instead, right after the write that spends
 * the budget has put its allowed prefix on the file: a kill in the middle
 * of a write, at the same byte on every run. GOUGE_FAULT_FILE=NAME counts
 * only the files of that name (e.g. sensors.h5, checkpoint.h5.tmp).
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <errno.h>
#include <limits.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/types.h>
#include <sys/uio.h>
#include <unistd.h>

static long long budget = -1; /* bytes still allowed; -1: not set up yet */
static char dir[PATH_MAX];
static size_t dir_len;
static int kill_mode;          /* GOUGE_FAULT_KILL=1: SIGKILL instead of ENOSPC */
static const char* only_file;  /* GOUGE_FAULT_FILE: count only files of this name */
static int die_after;          /* the budget is spent: die after this write */

static void setup(void) {
  if (budget != -1) return;
  const char* d = getenv("GOUGE_FAULT_DIR");
  const char* b = getenv("GOUGE_FAULT_WRITE_BYTES");
  if (!d || !b || !realpath(d, dir)) {
    budget = LLONG_MAX; /* not configured: a transparent library */
    return;
  }
  dir_len = strlen(dir);
  budget = atoll(b);
  const char* k = getenv("GOUGE_FAULT_KILL");
  kill_mode = k && strcmp(k, "1") == 0;
  only_file = getenv("GOUGE_FAULT_FILE");
}

/* True when fd is a file under the fault directory. */
static int watched(int fd) {
  char link[64], path[PATH_MAX];
  snprintf(link, sizeof link, "/proc/self/fd/%d", fd);
  ssize_t n = readlink(link, path, sizeof path - 1);
  if (n <= 0) return 0;
  path[n] = 0;
  if (only_file) {
    const char* base = strrchr(path, '/');
    if (!base || strcmp(base + 1, only_file) != 0) return 0;
  }
  return strncmp(path, dir, dir_len) == 0 && (path[dir_len] == '/' || path[dir_len] == 0);
}

/* How many of `count` bytes may go to fd: count, fewer, or -1 (ENOSPC). */
static long long allow(int fd, size_t count) {
  setup();
  if (budget == LLONG_MAX || count == 0 || !watched(fd)) return (long long)count;
  if (budget <= 0) {
    errno = ENOSPC;
    return -1;
  }
  long long k = (long long)count < budget ? (long long)count : budget;
  budget -= k;
  if (kill_mode && budget == 0) die_after = 1;
  return k;
}

/* The result of a write; in kill mode, the last write before the kill. */
static ssize_t done(ssize_t r) {
  if (die_after) kill(getpid(), SIGKILL);
  return r;
}

typedef ssize_t (*write_fn)(int, const void*, size_t);
typedef ssize_t (*pwrite_fn)(int, const void*, size_t, off_t);
typedef ssize_t (*writev_fn)(int, const struct iovec*, int);
typedef ssize_t (*pwritev_fn)(int, const struct iovec*, int, off_t);
typedef size_t (*fwrite_fn)(const void*, size_t, size_t, FILE*);
static fwrite_fn real_fwrite;
static write_fn real_write;
static pwrite_fn real_pwrite, real_pwrite64;
static writev_fn real_writev;
static pwritev_fn real_pwritev;
#define LOAD(name)                                                                                 \
  if (!real_##name) *(void**)&real_##name = dlsym(RTLD_NEXT, #name)

ssize_t write(int fd, const void* buf, size_t count) {
  LOAD(write);
  long long k = allow(fd, count);
  if (k < 0) return -1;
  return done(real_write(fd, buf, (size_t)k));
}

ssize_t pwrite(int fd, const void* buf, size_t count, off_t off) {
  LOAD(pwrite);
  long long k = allow(fd, count);
  if (k < 0) return -1;
  return done(real_pwrite(fd, buf, (size_t)k, off));
}

ssize_t pwrite64(int fd, const void* buf, size_t count, off_t off) {
  LOAD(pwrite64);
  long long k = allow(fd, count);
  if (k < 0) return -1;
  return done(real_pwrite64(fd, buf, (size_t)k, off));
}

/* Vectored writes: the allowed prefix is written as one plain write. */
static ssize_t vec(int fd, const struct iovec* iov, int n, off_t off, int positioned) {
  size_t total = 0;
  for (int i = 0; i < n; ++i)
    total += iov[i].iov_len;
  long long k = allow(fd, total);
  if (k < 0) return -1;
  if ((size_t)k == total)
    return done(positioned ? real_pwritev(fd, iov, n, off) : real_writev(fd, iov, n));
  /* Short: only the first k bytes, the first buffers in order. */
  int m = 0;
  size_t left = (size_t)k;
  struct iovec cut[64];
  while (m < n && m < 64 && left > 0) {
    cut[m] = iov[m];
    if (cut[m].iov_len > left) cut[m].iov_len = left;
    left -= cut[m].iov_len;
    ++m;
  }
  return done(positioned ? real_pwritev(fd, cut, m, off) : real_writev(fd, cut, m));
}

ssize_t writev(int fd, const struct iovec* iov, int n) {
  LOAD(writev);
  LOAD(pwritev);
  return vec(fd, iov, n, 0, 0);
}

ssize_t pwritev(int fd, const struct iovec* iov, int n, off_t off) {
  LOAD(writev);
  LOAD(pwritev);
  return vec(fd, iov, n, off, 1);
}

size_t fwrite(const void* buf, size_t size, size_t n, FILE* stream) {
  LOAD(fwrite);
  if (size == 0 || n == 0) return 0;
  long long k = allow(fileno(stream), size * n);
  if (k < 0) return 0;
  size_t r = real_fwrite(buf, size, (size_t)k / size, stream);
  if (die_after) {
    fflush(stream);
    kill(getpid(), SIGKILL);
  }
  return r;
}
