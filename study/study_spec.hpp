#pragma once
/// @file study_spec.hpp
/// A study: a base scene and what varies over it (docs/study-format.md).
///
///  - [grid]: the cartesian product of the listed values of scene keys,
///    named by their dotted paths ("limiter.dv_max_mps");
///  - [random]: distributions of scene keys, drawn anew for every variant;
///  - [cloud]: a generated formation (random starts in a box, slots on a
///    grid), replacing the base scene's UAVs and slots;
///  - samples: random draws per grid point.
///
/// Variant i is grid point i / samples, draw i % samples. It is a function
/// of the study and i alone (variants.hpp), so it is the same on every
/// machine, in every shard and whatever the number of threads.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "io/bad_input.hpp"

namespace uavform::study {

/// A mistake in a study file: one line "FILE:LINE: KEY: reason" (exit 2).
class StudyError : public BadInput {
 public:
  using BadInput::BadInput;
};

/// How a scene key holds its value (found by asking the scene parser).
enum class KeyKind { kNumber, kInteger, kVector3, kString, kBool };
/// String and boolean keys are varied on a grid only, by their values' names.
inline bool IsCategorical(KeyKind k) { return k == KeyKind::kString || k == KeyKind::kBool; }

/// A varied scene key. Keys under "uav." apply to every UAV independently.
struct VariedKey {
  std::string key;       ///< dotted path, e.g. "game.weight_scale" or "uav.position_m"
  KeyKind kind = KeyKind::kNumber;
  bool per_uav = false;  ///< "uav.*": one value per UAV
  int line = 0;          ///< in the study file
};

struct GridAxis {
  VariedKey key;
  /// The values; a vector key's value has 3 components, a scalar's 1. A
  /// string or boolean key's value i is {i}: its place in labels.
  std::vector<std::vector<double>> values;
  std::vector<std::string> labels;  ///< string and boolean keys: the values as written ("sng", "true")
};

enum class Distribution { kUniform, kLogUniform, kNormal, kJitterNormal, kJitterUniform };
const char* ToString(Distribution d);

struct RandomKey {
  VariedKey key;
  Distribution dist = Distribution::kUniform;
  /// uniform, log_uniform: [lo, hi]; normal: [mean, sd] (one draw sets every
  /// component of a vector key); jitter_*: per-component sd or half-width,
  /// added to the base value (independent draws per component).
  std::vector<double> params;
};

/// A generated formation: n_uav UAVs start uniformly in a box around the
/// base's relative origin at its altitude (at least min_spacing_m apart) and
/// fly into a grid of slots behind the leader, slot_spacing_m apart.
struct CloudSpec {
  int n_uav_min = 0, n_uav_max = 0;  ///< drawn uniformly in [min, max]
  double box_m[3] = {200, 200, 40};
  double min_spacing_m = 10;
  double slot_spacing_m = 20;
  /// When N c d would exceed this (K = 1 - N c d near 0 or negative), c and
  /// d are scaled down together so that N c d equals it.
  double max_cd_product = 0.5;
  int line = 0;
};

/// The rankings `keep` can save (keep_by), as listed in messages.
inline constexpr const char* kKeepByChoices = "t_converged, w_final, min_separation";
/// Whether name is one of kKeepByChoices.
inline bool IsKeepByName(const std::string& name) {
  return name == "t_converged" || name == "w_final" || name == "min_separation";
}

struct StudySpec {
  std::string name;
  std::string description;
  std::string source;       ///< the study file, as given
  std::string base;         ///< as written: a built-in scene name or a path
  std::string base_source;  ///< the resolved base: a file path, or "NAME (built-in)"
  std::string base_text;    ///< the base scene's TOML text
  long samples = 1;
  std::uint64_t seed = 0;
  long keep = 0;            ///< run folders of `keep` variants of each ranking of keep_by
  /// What `keep` saves (SelectKept): "t_converged" (the slowest or failed and
  /// the fastest), "w_final" (the largest final w), "min_separation" (the
  /// closest approaches); not part of the study's hash.
  std::vector<std::string> keep_by = {"t_converged", "min_separation"};
  /// Draw the random values (and the turbulence's seed) of sample d alike at
  /// every grid point, so that the grid's settings are compared on the same
  /// starts and the same air; by default every variant draws its own.
  bool common_draws = false;
  std::vector<GridAxis> grid;
  std::vector<RandomKey> random;
  std::optional<CloudSpec> cloud;

  long grid_points() const;
  long variant_count() const { return grid_points() * samples; }
};

/// Reads and checks a study file: every key, every distribution against its
/// key (a grid value or a range end that makes the base scene invalid is an
/// error), the base scene itself. Throws StudyError, or BadInput when the
/// study file or its base scene cannot be read; nothing is written.
StudySpec LoadStudyFile(const std::filesystem::path& path);
/// The same from text; source_name is used in messages, and paths in it
/// (base) are relative to source_dir.
StudySpec ParseStudy(std::string_view toml_text, const std::string& source_name, const std::filesystem::path& source_dir);

/// The resolved study as canonical JSON text (every key, the base scene's
/// text, seed, counts): what a study folder stores so that its variants can
/// be made again without the study file.
std::string ResolvedStudyJson(const StudySpec& s);
/// The study from ResolvedStudyJson's text. Throws StudyError.
StudySpec StudyFromResolvedJson(const std::string& json_text, const std::string& source_name);
/// A 64-bit FNV-1a hash of ResolvedStudyJson, in hex: shards of one study
/// carry it, and merge refuses shards of another. (Not cryptographic.)
std::string StudyHash(const StudySpec& s);

}  // namespace uavform::study
