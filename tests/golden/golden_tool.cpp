// golden_tool: writes, compares and diffs the golden files (tests/golden/README.md).
//
//   golden_tool --write DIR [--commit C] [--dirty] [--only SET]...
//   golden_tool --compare DIR [--threads N] [--only SET]... [--verbose]
//   golden_tool --diff OLD_DIR NEW_DIR [--only SET]...
//   golden_tool --list
//
// Exit codes: 0 all within tolerance, 1 a difference out of tolerance (or a
// checksum mismatch), 2 bad usage or a missing / malformed golden file.
#include "golden.hpp"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

using namespace gouge::golden;

namespace {
int usage(const char* why) {
  std::fprintf(stderr,
               "golden_tool: %s\n"
               "usage: golden_tool --write DIR [--commit C] [--dirty] [--only SET]...\n"
               "       golden_tool --compare DIR [--threads N] [--only SET]... [--verbose]\n"
               "       golden_tool --diff OLD_DIR NEW_DIR [--only SET]...\n"
               "       golden_tool --list\n",
               why);
  return 2;
}
} // namespace

int main(int argc, char** argv) {
  std::string mode, dir, dir2;
  std::vector<std::string> only;
  Provenance prov;
  int threads = 1;
  bool verbose = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&](const char* what) -> std::string {
      if (i + 1 >= argc) {
        usage((a + " needs " + what).c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--write" || a == "--compare") {
      mode = a;
      dir = next("a directory");
    } else if (a == "--diff") {
      mode = a;
      dir = next("two directories");
      dir2 = next("two directories");
    } else if (a == "--list") {
      mode = a;
    } else if (a == "--only") {
      only.push_back(next("a set name"));
    } else if (a == "--commit") {
      prov.commit = next("a commit id");
    } else if (a == "--dirty") {
      prov.dirty = true;
    } else if (a == "--threads") {
      const std::string v = next("a thread count");
      char* end = nullptr;
      const long n = std::strtol(v.c_str(), &end, 10);
      if (*end || n < 1 || n > 1024)
        return usage(("--threads must be an integer in 1..1024, got \"" + v + "\"").c_str());
      threads = int(n);
    } else if (a == "--verbose") {
      verbose = true;
    } else {
      return usage(("unknown argument \"" + a + "\"").c_str());
    }
  }
  if (mode.empty()) return usage("one of --write, --compare, --diff, --list is required");
  const std::vector<std::string> all = set_names();
  if (mode == "--list") {
    for (const auto& n : all)
      std::printf("%s\n", n.c_str());
    return 0;
  }
  for (const auto& o : only) {
    bool known = false;
    for (const auto& n : all)
      known = known || n == o;
    if (!known) {
      std::string list;
      for (const auto& n : all)
        list += " " + n;
      return usage(("unknown set \"" + o + "\"; the sets are:" + list).c_str());
    }
  }
  const std::vector<std::string>& sets = only.empty() ? all : only;

  int failed = 0, cases = 0, values = 0;
  for (const auto& name : sets) {
    try {
      if (mode == "--write") {
        const Set s = evaluate(name, threads);
        write_set(dir, s, prov);
        std::printf("wrote %s/%s.json (%zu cases)\n", dir.c_str(), name.c_str(), s.cases.size());
        continue;
      }
      const Set gold = read_set(dir, name);
      const Set now = mode == "--diff" ? read_set(dir2, name) : evaluate(name, threads);
      const Report r = compare(gold, now, verbose);
      failed += r.failed_cases;
      values += r.compared_values;
      cases += int(gold.cases.size());
    } catch (const std::exception& e) {
      std::fprintf(stderr, "golden_tool: %s\n", e.what());
      return 2;
    }
  }
  if (mode == "--write") return 0;
  std::string names;
  for (const auto& n : sets)
    names += (names.empty() ? "" : ", ") + n;
  std::printf("golden (%s): %d cases, %d values compared%s: %s\n", names.c_str(), cases, values,
              threads > 1 ? (" at " + std::to_string(threads) + " threads").c_str() : "",
              failed ? (std::to_string(failed) + " case(s) FAILED").c_str() : "all match");
  return failed ? 1 : 0;
}
