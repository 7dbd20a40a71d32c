#include "verify/snapshot_manifest.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <regex>
#include <sstream>
#include <utility>

#include "io/read_file.hpp"

namespace uavform::verify {
namespace {

namespace fs = std::filesystem;
// ordered_json keeps the keys in the order written: "format" first.
using json = nlohmann::ordered_json;

constexpr const char* kFormat = "uavform snapshot 1";

std::string JoinTimes(const std::vector<double>& t) {
  std::string s;
  for (double v : t) s += (s.empty() ? "" : ",") + FormatSnapshotTime(v);
  return s;
}
std::string Join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ",") + x;
  return s;
}

// "KEY X (baseline), Y (this run)" for each differing key, joined by "; ".
class Differences {
 public:
  Differences(std::string expected_label, std::string actual_label)
      : expected_(std::move(expected_label)), actual_(std::move(actual_label)) {}
  void Add(const std::string& key, const std::string& expected, const std::string& actual) {
    if (expected == actual) return;
    text_ += (text_.empty() ? "" : "; ") + key + " " + Shown(expected) + " (" + expected_ + "), " + Shown(actual) +
             " (" + actual_ + ")";
  }
  bool empty() const { return text_.empty(); }
  const std::string& text() const { return text_; }

 private:
  static std::string Shown(const std::string& v) { return v.empty() ? "(none)" : v; }
  std::string expected_, actual_, text_;
};

}  // namespace

std::string FormatSnapshotTime(double t_s) {
  const long long us = std::llround(t_s * 1e6);
  const unsigned long long mag = static_cast<unsigned long long>(us < 0 ? -us : us);
  char buf[48];
  std::snprintf(buf, sizeof buf, "%s%llu.%06llu", us < 0 ? "-" : "", mag / 1000000ull, mag % 1000000ull);
  std::string s = buf;
  while (s.back() == '0') s.pop_back();
  if (s.back() == '.') s.pop_back();
  return s;
}

namespace {
constexpr uint64_t kFnvOffsetBasis = 0xcbf29ce484222325ull;  // FNV-1a, 64 bits
constexpr uint64_t kFnvPrime = 1099511628211ull;

std::string Hex16(uint64_t h) {
  char out[20];
  std::snprintf(out, sizeof out, "%016llx", static_cast<unsigned long long>(h));
  return out;
}
}  // namespace

std::string Fnv1a64(std::span<const unsigned char> bytes) {
  uint64_t h = kFnvOffsetBasis;
  for (unsigned char b : bytes) h = (h ^ b) * kFnvPrime;
  return Hex16(h);
}

std::string FileFnv1a64(const fs::path& file) {
  std::ifstream f(file, std::ios::binary);
  if (!f) throw std::runtime_error("FileFnv1a64(" + file.string() + "): cannot open");
  uint64_t h = kFnvOffsetBasis;
  char buf[1 << 16];
  while (f) {
    f.read(buf, sizeof buf);
    for (std::streamsize i = 0; i < f.gcount(); ++i) h = (h ^ static_cast<unsigned char>(buf[i])) * kFnvPrime;
  }
  return Hex16(h);
}

std::pair<std::string, std::string> MesaAndLlvmVersions(const std::string& gl) {
  std::smatch m;
  std::string mesa, llvm;
  if (std::regex_search(gl, m, std::regex(R"(Mesa ([0-9][0-9A-Za-z.\-]*))"))) mesa = m[1];
  if (std::regex_search(gl, m, std::regex(R"(LLVM ([0-9][0-9.]*))"))) llvm = m[1];
  return {mesa, llvm};
}

std::string ManifestJson(const SnapshotManifest& m) {
  json options = json::object();
  for (const auto& [k, v] : m.options) options[k] = v;
  json j = json::object();
  j["format"] = kFormat;
  j["uavform_version"] = m.uavform_version;
  j["renderer"] = {{"backend", m.renderer.backend},
                   {"gl", m.renderer.gl},
                   {"mesa_version", m.renderer.mesa_version},
                   {"llvm_version", m.renderer.llvm_version},
                   {"llvmpipe_threads", m.renderer.llvmpipe_threads},
                   {"environment", m.renderer.environment},
                   {"freetype_version", m.renderer.freetype_version},
                   {"font", m.renderer.font},
                   {"font_fnv1a64", m.renderer.font_fnv1a64}};
  j["size"] = m.size;
  j["views"] = m.views;
  j["times_s"] = m.times_s;
  j["options"] = options;
  j["input"] = {{"scene", m.scene}, {"trajectory_fnv1a64", m.trajectory_fnv1a64}};
  j["images"] = m.images;
  return j.dump(2) + "\n";
}

bool IsSnapshotImageName(const std::string& p) {
  static const std::regex kName(R"((inertial|relative)/t_-?[0-9]+(\.[0-9]+)?\.png)");
  return std::regex_match(p, kName);
}

SnapshotManifest ParseManifest(const std::string& text, const std::string& where) {
  try {
    const json j = json::parse(text);
    if (!j.is_object() || j.value("format", "") != kFormat) {
      throw ManifestError(where + ": not a uavform snapshot.json: \"format\" is not \"" + kFormat + "\"");
    }
    // A member of o by its dotted path from the top, of the kind wanted:
    // a missing one or one of another type is named.
    auto member = [&](const json& o, const std::string& path, const char* key, json::value_t kind, const char* kind_name) -> const json& {
      const auto it = o.find(key);
      if (it == o.end()) throw ManifestError(where + ": not a uavform snapshot.json: " + path + " is missing");
      if (it->type() != kind && !(kind == json::value_t::number_float && it->is_number())) {
        throw ManifestError(where + ": not a uavform snapshot.json: " + path + " is " + it->type_name() + ", not " + kind_name);
      }
      return *it;
    };
    auto text_of = [&](const json& o, const std::string& path, const char* key) {
      return member(o, path, key, json::value_t::string, "a string").get<std::string>();
    };
    auto texts = [&](const json& o, const std::string& path, const char* key) {
      std::vector<std::string> out;
      for (const json& v : member(o, path, key, json::value_t::array, "an array")) {
        if (!v.is_string()) throw ManifestError(where + ": not a uavform snapshot.json: " + path + " holds " + v.type_name() + ", not strings");
        out.push_back(v.get<std::string>());
      }
      return out;
    };
    SnapshotManifest m;
    m.uavform_version = text_of(j, "uavform_version", "uavform_version");
    const json& r = member(j, "renderer", "renderer", json::value_t::object, "an object");
    auto renderer = [&](const char* key) { return text_of(r, std::string("renderer.") + key, key); };
    m.renderer = {renderer("backend"),          renderer("gl"),          renderer("mesa_version"),
                  renderer("llvm_version"),     renderer("llvmpipe_threads"), renderer("environment"),
                  renderer("freetype_version"), renderer("font"),        renderer("font_fnv1a64")};
    m.size = text_of(j, "size", "size");
    m.views = texts(j, "views", "views");
    for (const json& t : member(j, "times_s", "times_s", json::value_t::array, "an array")) {
      if (!t.is_number()) throw ManifestError(where + ": not a uavform snapshot.json: times_s holds " + std::string(t.type_name()) + ", not numbers");
      m.times_s.push_back(t.get<double>());
    }
    for (const auto& [k, v] : member(j, "options", "options", json::value_t::object, "an object").items()) {
      if (!v.is_string()) throw ManifestError(where + ": not a uavform snapshot.json: options." + k + " is " + v.type_name() + ", not a string");
      m.options.emplace_back(k, v.get<std::string>());
    }
    const json& input = member(j, "input", "input", json::value_t::object, "an object");
    m.scene = text_of(input, "input.scene", "scene");
    m.trajectory_fnv1a64 = text_of(input, "input.trajectory_fnv1a64", "trajectory_fnv1a64");
    m.images = texts(j, "images", "images");
    // The list names files to replace or remove: only snapshot image names
    // inside the folder ("<view>/t_<time>.png"), never a path elsewhere.
    for (const std::string& img : m.images) {
      if (!IsSnapshotImageName(img)) {
        throw ManifestError(where + ": images: \"" + img + "\" is not a snapshot image name (<view>/t_<time>.png)");
      }
    }
    return m;
  } catch (const json::exception& e) {
    throw ManifestError(where + ": not a uavform snapshot.json: " + e.what());
  }
}

SnapshotManifest ReadManifest(const fs::path& file) {
  if (const std::string why = io::WhyNotAFile(file); !why.empty()) throw ManifestError(file.string() + ": cannot read: " + why);
  // A manifest is a few kB; a huge file (a sparse one) would be read whole.
  constexpr std::uintmax_t kMaxManifestBytes = 16u << 20;
  std::error_code ec;
  if (const std::uintmax_t n = fs::file_size(file, ec); !ec && n > kMaxManifestBytes) {
    throw ManifestError(file.string() + ": " + std::to_string(n) + " bytes, more than the 16 MiB of any snapshot manifest");
  }
  return ParseManifest(io::ReadWholeFile(file), file.string());
}

std::vector<std::string> ManifestNotes(const SnapshotManifest& b, const SnapshotManifest& n, const std::string& bl,
                                       const std::string& nl) {
  std::vector<std::string> notes;
  Differences renderer(bl, nl);
  renderer.Add("backend", b.renderer.backend, n.renderer.backend);
  renderer.Add("gl", b.renderer.gl, n.renderer.gl);
  renderer.Add("llvmpipe_threads", b.renderer.llvmpipe_threads, n.renderer.llvmpipe_threads);
  renderer.Add("environment", b.renderer.environment, n.renderer.environment);
  renderer.Add("freetype_version", b.renderer.freetype_version, n.renderer.freetype_version);
  renderer.Add("font", b.renderer.font, n.renderer.font);
  renderer.Add("font_fnv1a64", b.renderer.font_fnv1a64, n.renderer.font_fnv1a64);
  if (!renderer.empty()) {
    notes.push_back("renderer differs: " + renderer.text() +
                    ". Images from another Mesa, LLVM, FreeType or font may differ by more than the tolerance.");
  }
  Differences options(bl, nl);
  options.Add("size", b.size, n.size);
  options.Add("views", Join(b.views), Join(n.views));
  options.Add("times_s", JoinTimes(b.times_s), JoinTimes(n.times_s));
  auto value = [](const SnapshotManifest& m, const std::string& k) {
    for (const auto& [key, v] : m.options) {
      if (key == k) return v;
    }
    return std::string();
  };
  std::vector<std::string> keys;
  for (const auto* m : {&b, &n}) {
    for (const auto& kv : m->options) {
      if (std::find(keys.begin(), keys.end(), kv.first) == keys.end()) keys.push_back(kv.first);
    }
  }
  for (const auto& k : keys) options.Add(k, value(b, k), value(n, k));
  if (!options.empty()) notes.push_back("options differ: " + options.text() + ".");
  Differences input(bl, nl);
  input.Add("scene", b.scene, n.scene);
  input.Add("trajectory_fnv1a64", b.trajectory_fnv1a64, n.trajectory_fnv1a64);
  if (!input.empty()) {
    notes.push_back("input differs: " + input.text() +
                    ". The simulation or the run folder changed, so the images show another flight.");
  }
  Differences version(bl, nl);
  version.Add("uavform", b.uavform_version, n.uavform_version);
  if (!version.empty()) notes.push_back("version differs: " + version.text() + ".");
  return notes;
}

}  // namespace uavform::verify
