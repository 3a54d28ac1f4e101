// Golden-file regression tier: small law configurations and short runs whose
// results are recorded to full precision in data/golden/*.json, and the
// comparison of a fresh evaluation against those files (tests/golden/README.md).
#pragma once

#include <map>
#include <string>
#include <vector>

namespace gouge::golden {

/// One recorded number. `unit` groups the values of a case for the absolute
/// floor of the tolerance (see Tolerance).
struct Value {
  std::string name;
  std::string unit;
  double v;
};

/// A value passes when |new - golden| <= rel |golden| + floor * scale, where
/// scale is the case's natural magnitude for the value's unit (`scale`, e.g.
/// the shear modulus for a stress) or, for a unit not listed there, the largest
/// |golden| among the case's values of that unit. `floor` covers values that
/// are round-off zeros (a force component that cancels, the stress of an
/// undeformed element), which no relative tolerance can.
struct Tolerance {
  double rel = 0;
  double floor = 0;
  std::map<std::string, double> scale;
};

struct Case {
  std::string name;
  std::string what; ///< one line: the configuration and what it exercises
  Tolerance tol;
  std::vector<Value> values;
  /// Runs only: FNV-1a 64 of the raw bits of the final state (hex), compared
  /// bitwise; empty for the law cases.
  std::string checksum;
};

/// A file of cases: one law, or one short run.
struct Set {
  std::string name; ///< file stem: data/golden/<name>.json
  std::string what;
  std::vector<Case> cases;
};

/// Names of every set, in file order: the law sets, then the runs.
std::vector<std::string> set_names();

/// Evaluates one set now. Runs use `threads` OpenMP threads, with the
/// parallel loops forced on at any scene size (parallel_min = 0) so that a
/// thread count above 1 really splits the work.
Set evaluate(const std::string& name, int threads = 1);

/// The producing commit and whether the tree had uncommitted changes.
struct Provenance {
  std::string commit = "unknown";
  bool dirty = false;
};

/// Writes `dir`/<set.name>.json (numbers with 17 significant digits).
void write_set(const std::string& dir, const Set& s, const Provenance& p);

/// Reads `dir`/<name>.json. Throws std::runtime_error naming the file and
/// what is wrong when it is missing or malformed.
Set read_set(const std::string& dir, const std::string& name);

/// Outcome of comparing a fresh set against its golden one.
struct Report {
  int failed_cases = 0;
  int failed_values = 0;
  int compared_values = 0;
};

/// Compares `now` against `gold` case by case with the golden file's
/// tolerances; prints every value that moved (bitwise) with its error and
/// whether that is out of tolerance, and for a run with a different checksum
/// the figures that moved. A missing or extra case, a mismatched checksum or
/// an out-of-tolerance value fails.
Report compare(const Set& gold, const Set& now, bool verbose);

} // namespace gouge::golden
