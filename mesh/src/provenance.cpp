// Provenance text: FNV-1a hash, quoting, comparison (provenance.hpp).
#include "gouge/mesh/provenance.hpp"

#include <cstdio>
#include <sstream>
#include <utility>
#include <vector>

namespace gouge::mesh {

uint64_t fnv1a64(const std::string& text) {
  uint64_t h = 14695981039346656037ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

std::string hash_hex(uint64_t h) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

std::string quote(const std::string& s) {
  std::string out = "\"";
  for (unsigned char c : s) {
    if (c == '\\' || c == '"') {
      out += '\\';
      out += char(c);
    } else if (c == '\n') {
      out += "\\n";
    } else if (c == '\r') {
      out += "\\r";
    } else if (c == '\t') {
      out += "\\t";
    } else if (c < 0x20 || c == 0x7f) {
      char buf[5];
      std::snprintf(buf, sizeof buf, "\\x%02x", unsigned(c));
      out += buf;
    } else {
      out += char(c);
    }
  }
  return out + "\"";
}

namespace {

// "key = value" lines, in order.
std::vector<std::pair<std::string, std::string>> key_lines(const std::string& text) {
  std::vector<std::pair<std::string, std::string>> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    const auto eq = line.find(" = ");
    if (eq == std::string::npos)
      out.push_back({line, ""});
    else
      out.push_back({line.substr(0, eq), line.substr(eq + 3)});
  }
  return out;
}

} // namespace

std::string mismatch(const Provenance& have, const Provenance& want) {
  if (!have.known())
    return "it records no provenance (a file written before gouge recorded one, or by another "
           "program)";
  if (have.mesher_version != want.mesher_version)
    return "it was built by mesher version " + std::to_string(have.mesher_version) +
           ", this gouge builds version " + std::to_string(want.mesher_version);
  if (have.shape_hash == want.shape_hash && have.shape_key == want.shape_key) return "";
  // Name the first differing key, in the order of the scene's key text, then
  // any key only the file has.
  const auto a = key_lines(have.shape_key), b = key_lines(want.shape_key);
  auto find = [](const std::vector<std::pair<std::string, std::string>>& v,
                 const std::string& k) -> const std::string* {
    for (const auto& [key, value] : v)
      if (key == k) return &value;
    return nullptr;
  };
  for (const auto& [key, value] : b) {
    const std::string* old = find(a, key);
    if (!old) return key + " is new: " + value;
    if (*old != value) return key + " changed: " + *old + " -> " + value;
  }
  for (const auto& [key, value] : a)
    if (!find(b, key)) return key + " is gone (was " + value + ")";
  // Same text, different hash: only an edited file gets here (the reader
  // checks the hash against the text).
  return "shape hash " + have.shape_hash + " differs from " + want.shape_hash;
}

} // namespace gouge::mesh
