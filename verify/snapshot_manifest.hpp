#pragma once
/// @file snapshot_manifest.hpp
/// snapshot.json: what made a set of snapshot images (`uavform snapshot`),
/// kept beside them in a baseline folder and in each fresh output folder.
/// It records the renderer (backend, OpenGL/Mesa/LLVM strings, llvmpipe's
/// thread count and other Mesa variables, FreeType's version, the font file
/// and its hash), the image size, views, times
/// and drawing options, the input (scene name and a hash of trajectory.csv)
/// and the list of images. Comparing two manifests tells a user why images
/// may differ: another Mesa or font, other options, another simulation.
/// GL-free; the JSON goes through nlohmann_json.

#include <filesystem>
#include <span>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "io/bad_input.hpp"

namespace uavform::verify {

/// A snapshot.json that cannot be read or is not one (bad input: exit 2).
class ManifestError : public BadInput {
 public:
  using BadInput::BadInput;
};

/// What produced the pixels.
struct RendererInfo {
  std::string backend;           ///< "osmesa" or "egl"
  std::string gl;                ///< "OpenGL 4.5 (Core Profile) Mesa 22.3.6; llvmpipe (LLVM 15.0.6, 256 bits)"
  std::string mesa_version;      ///< "22.3.6" (from gl; empty when not Mesa)
  std::string llvm_version;      ///< "15.0.6" (from gl; empty when not llvmpipe)
  std::string llvmpipe_threads;  ///< LP_NUM_THREADS at render time
  std::string environment;       ///< other Mesa variables set (LP_*, GALLIUM_*, MESA_*, LIBGL_*), "NAME=VALUE ..."
  std::string freetype_version;  ///< FreeType at run time: it rasterises the text
  std::string font;              ///< the font file the overlay text is drawn with
  std::string font_fnv1a64;      ///< FileFnv1a64 of it
};

struct SnapshotManifest {
  std::string uavform_version;
  RendererInfo renderer;
  std::string size;                ///< "1280x720"
  std::vector<std::string> views;  ///< "inertial", "relative"
  std::vector<double> times_s;
  /// Drawing options by name, as text: {"camera", "auto"}, {"mesh_scale", "0"}, ...
  std::vector<std::pair<std::string, std::string>> options;
  std::string scene;               ///< the run's scene name
  std::string trajectory_fnv1a64;  ///< FileFnv1a64 of the run's trajectory.csv
  std::vector<std::string> images; ///< relative paths, "inertial/t_30.png"
};

/// True for the names snapshot images have: "<view>/t_<time>.png" with
/// view inertial or relative and time digits with an optional fraction.
bool IsSnapshotImageName(const std::string& path);

/// The document, pretty-printed, ending in a newline.
std::string ManifestJson(const SnapshotManifest& m);
/// Parses a document ManifestJson wrote. where names the file in errors:
/// "WHERE: not a uavform snapshot.json: <reason>". Throws ManifestError.
SnapshotManifest ParseManifest(const std::string& text, const std::string& where);
/// Reads and parses dir/snapshot.json. Throws BadInput (ManifestError when
/// the file is read but is not a manifest).
SnapshotManifest ReadManifest(const std::filesystem::path& file);

/// Notes for the report and the console, one per kind of difference between
/// two manifests (a baseline's and this run's: labels "baseline", "this run"),
/// empty when they agree:
///   "renderer differs: gl X (baseline), Y (this run). Images from another ..."
///   "options differ: mesh_scale 0 (baseline), 2 (this run)."
///   "input differs: trajectory_fnv1a64 X (baseline), Y (this run). The simulation ..."
///   "version differs: uavform 0.1.0 (baseline), 0.2.0 (this run)."
std::vector<std::string> ManifestNotes(const SnapshotManifest& expected, const SnapshotManifest& actual,
                                       const std::string& expected_label = "baseline",
                                       const std::string& actual_label = "this run");

/// Mesa's and LLVM's versions from a GlContext::Describe() string ("" when absent).
std::pair<std::string, std::string> MesaAndLlvmVersions(const std::string& gl_description);

/// 64-bit FNV-1a of a file's bytes as 16 hex digits (enough to notice a
/// different font, mesh or trajectory; not a security hash). Throws
/// std::runtime_error when the file cannot be read.
std::string FileFnv1a64(const std::filesystem::path& file);

/// The same hash of bytes in memory (the shipped mesh, compiled in).
std::string Fnv1a64(std::span<const unsigned char> bytes);

/// A time as it appears in an image name: rounded to the microsecond,
/// without trailing zeros: 0 -> "0", 30.5 -> "30.5", 0.1 + 0.2 -> "0.3", -1.25 -> "-1.25".
std::string FormatSnapshotTime(double t_s);

}  // namespace uavform::verify
