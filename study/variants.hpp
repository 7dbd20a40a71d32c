#pragma once
/// @file variants.hpp
/// The variants of a study. Variant i is made from the study and i alone:
/// grid point g = i / samples, draw i % samples, and every random value from
/// a counter-based stream seeded by (seed, i, the key's name), so variant 417
/// is the same on every machine, in every shard, whatever the number of
/// threads, and adding a key does not change the draws of the others.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "sim/random_stream.hpp"
#include "study/study_spec.hpp"

namespace uavform::study {

/// One variant: its exact scene file and the values its varied keys took.
struct Variant {
  long index = 0;
  std::string scene_toml;      ///< a normal scene file; `uavform simulate` accepts it
  std::vector<double> varied;  ///< one per VariantMaker::columns() entry
  /// Why the variant cannot be a scene at all (a cloud that does not fit its
  /// box); empty otherwise. Such a variant is recorded as invalid.
  std::string problem;
};

/// Makes variants of one study; thread-safe (Make() is const).
class VariantMaker {
 public:
  /// Throws StudyError if the base scene cannot be read.
  explicit VariantMaker(const StudySpec& spec);
  ~VariantMaker();
  VariantMaker(const VariantMaker&) = delete;
  VariantMaker& operator=(const VariantMaker&) = delete;

  /// The names of the varied values, in results.csv order: each grid and
  /// random key by its dotted path, vector components as key[0..2], per-UAV
  /// keys as uav[ID].key (for the base scene's UAVs; with a cloud, the UAVs
  /// differ per variant and only cloud.n_uav and cloud.cd_scale are listed).
  const std::vector<std::string>& columns() const;

  /// Variant index (0 <= index < spec.variant_count()). Throws
  /// std::out_of_range otherwise. A variant whose values cannot make a scene
  /// (a cloud that does not fit its box) still gets its values; the scene
  /// then fails to parse and the study records it as invalid.
  Variant Make(long index) const;
  /// Make(index).varied without writing the scene's text, which is most of
  /// Make's time (a merge checks every row's values against the study).
  std::vector<double> Varied(long index) const;

 private:
  Variant Build(long index, bool scene_text) const;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The counter stream of variant draws (sim/random_stream.hpp).
using DrawStream = RandomStream;
using ::uavform::Fnv1a64;

}  // namespace uavform::study
