#pragma once
/// @file baseline.hpp
/// A snapshot baseline: a folder of expected images, <view>/t_<time>.png,
/// and the snapshot.json that made them (snapshot_manifest.hpp), committed
/// by a user and checked in CI by `uavform snapshot`. This file holds what
/// the command does with one, apart from rendering: finding it before
/// anything is rendered, checking fresh images against it (Check), and
/// replacing it with them (PlanUpdate, then ApplyUpdate), saying what
/// changed. GL-free.

#include <filesystem>
#include <string>
#include <vector>

#include "verify/folder_compare.hpp"
#include "verify/image_compare.hpp"
#include "verify/snapshot_manifest.hpp"

namespace uavform::verify {

/// The manifest's name in a baseline folder and in a fresh snapshot folder.
inline constexpr const char* kManifestName = "snapshot.json";

/// A baseline folder as found before anything is rendered.
struct Baseline {
  std::filesystem::path dir;
  bool exists = false;        ///< the folder holds a snapshot.json
  SnapshotManifest manifest;  ///< when it exists
};

/// Finds the baseline in dir. Throws BadInput (messages begin "--baseline
/// DIR: ") when dir is a file, when its snapshot.json cannot be read, when
/// there is no baseline and update is false ("no such folder", "no
/// snapshot.json"), and when update is true but dir holds other files and
/// no snapshot.json (an update writes only into a new or empty folder or
/// over an earlier baseline).
Baseline FindBaseline(const std::filesystem::path& dir, bool update);

/// Removes from dir the images its snapshot.json lists that are not in
/// keep, so a folder never mixes two snapshots' images; other files stay.
/// Nothing happens when dir has no readable snapshot.json.
void RemoveListedImages(const std::filesystem::path& dir, const std::vector<std::string>& keep);

/// The baseline against this run's images.
struct BaselineCheck {
  FolderComparison comparison;     ///< expected: the baseline's PNGs; actual: images in fresh_dir
  std::vector<std::string> notes;  ///< ManifestNotes(baseline, now)
};

/// Compares every PNG of the baseline with images (relative paths under
/// fresh_dir) on `jobs` threads. Throws ImageReadError for an image that
/// cannot be read.
BaselineCheck Check(const Baseline& baseline, const SnapshotManifest& now, const std::filesystem::path& fresh_dir,
                    const std::vector<std::string>& images, const CompareTolerance& tol, int jobs);

/// What an update does to one image of the baseline.
enum class ImageChange {
  kAdded,          ///< not in the baseline before
  kChanged,        ///< outside the tolerance (reason: FailureReason)
  kChangedWithin,  ///< different pixels within the tolerance (reason: the figures)
  kUnchanged,      ///< pixel for pixel the same: the file is left as it is
  kRemoved,        ///< listed by the old snapshot.json, not rendered now
  kKept,           ///< in the folder, not rendered now and not listed by the old snapshot.json
};

struct ImageUpdate {
  ImageChange change = ImageChange::kAdded;
  std::string path;    ///< relative, "inertial/t_30.png"
  std::string reason;  ///< for kChanged and kChangedWithin
};

/// An update, planned: nothing is written until ApplyUpdate.
struct BaselineUpdate {
  std::filesystem::path baseline_dir, fresh_dir;
  bool baseline_existed = false;
  FolderComparison before;         ///< the old baseline against this run (empty when there was none)
  std::vector<std::string> notes;  ///< ManifestNotes(old, now), when there was a baseline
  SnapshotManifest manifest;       ///< now: the new snapshot.json
  /// Every image rendered now, in the order given, then every image of
  /// the old baseline that is not, in path order.
  std::vector<ImageUpdate> images;
  int Count(ImageChange c) const;
};

/// Compares the old baseline (if any) with this run's images and decides
/// what happens to each. Throws ImageReadError for an image that cannot be
/// read.
BaselineUpdate PlanUpdate(const Baseline& baseline, const SnapshotManifest& now, const std::filesystem::path& fresh_dir,
                          const std::vector<std::string>& images, const CompareTolerance& tol, int jobs);

/// Copies the added and changed images into the baseline, removes the
/// removed ones (and their folders when empty), and writes snapshot.json,
/// every file atomically. Throws std::runtime_error naming a file that
/// cannot be written or removed.
void ApplyUpdate(const BaselineUpdate& plan);

}  // namespace uavform::verify
