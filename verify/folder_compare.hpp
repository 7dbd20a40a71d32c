#pragma once
/// @file folder_compare.hpp
/// Compares two sets of PNG images paired by their path relative to their
/// folder (recursively): the expected images (a baseline, `compare`'s A) and
/// the actual ones (B). Every path ends up as one of
///   matching   in both, within the tolerance (image_compare.hpp)
///   differing  in both, outside the tolerance or of another size
///   missing    among the expected images only
///   extra      among the actual images only
/// Only files ending in .png count (any case); names beginning with a dot
/// (hidden files, the temporaries of io/atomic_write.hpp, .git) are skipped
/// at every level. GL-free.

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "image/png_io.hpp"
#include "verify/image_compare.hpp"

namespace uavform::verify {

/// A folder or image that cannot be read (bad input: the CLI exits 2).
/// what() names the file and the reason.
using image::ImageReadError;

enum class ImageStatus { kMatching, kDiffering, kMissing, kExtra };
const char* ToString(ImageStatus s);  ///< "matching", "differing", "missing", "extra"

struct ImagePair {
  std::string path;  ///< relative, '/'-separated: "inertial/t_30.png"
  ImageStatus status = ImageStatus::kMatching;
  CompareResult result;  ///< for kMatching and kDiffering
  PixelBox close_up;     ///< kDiffering of the same size: FailureCloseUp, the region a report enlarges
  int expected_width = 0, expected_height = 0;  ///< 0 when missing from that side
  int actual_width = 0, actual_height = 0;
  double seconds = 0;  ///< reading and comparing this pair
};

struct FolderComparison {
  std::filesystem::path expected_dir, actual_dir;
  CompareTolerance tolerance;
  std::vector<ImagePair> images;  ///< every path of either side, sorted by path (bytewise)
  int matching = 0, identical = 0, differing = 0, missing = 0, extra = 0;  ///< identical: of the matching
  double seconds = 0;  ///< wall time of the whole comparison

  bool ok() const { return differing == 0 && missing == 0 && extra == 0; }
  int failing() const { return differing + missing + extra; }
  /// "6 images: 3 matching (2 bit-identical), 1 differing, 1 missing, 1 extra"
  std::string Summary() const;
  /// One line per failing image, in path order, naming each side by its label:
  ///   "differs  inertial/t_30.png: 98.1234 % of pixels within tolerance, mean |diff| 0.812, max |diff| 87"
  ///   "differs  inertial/t_0.png: 640x360 in A, 320x180 in B"
  ///   "missing  relative/t_60.png: in A, not in B"
  ///   "extra    relative/t_45.png: in B, not in A"
  std::vector<std::string> FailureLines(const std::string& expected_label, const std::string& actual_label) const;
};

/// The one-line reason for a failing pair, as in FailureLines but without
/// the status word and the path: "in A, not in B", "640x360 in A, 320x180 in B", the figures.
std::string FailureReason(const ImagePair& p, const std::string& expected_label, const std::string& actual_label);

/// Relative paths of the PNG files under dir, sorted. Throws ImageReadError
/// when dir is not a readable folder ("DIR: no such folder", "DIR: is a file, not a folder").
std::vector<std::string> ListPngFiles(const std::filesystem::path& dir);

/// Compares expected_dir/p for p in expected with actual_dir/q for q in
/// actual (relative paths, each list without duplicates), reading and
/// comparing on `jobs` threads. The result does not depend on jobs. Throws
/// ImageReadError for an image that cannot be read (the first in path order).
FolderComparison ComparePngSets(const std::filesystem::path& expected_dir, const std::vector<std::string>& expected,
                                const std::filesystem::path& actual_dir, const std::vector<std::string>& actual,
                                const CompareTolerance& tol, int jobs);

/// ComparePngSets over every PNG under each folder.
FolderComparison CompareFolders(const std::filesystem::path& expected_dir, const std::filesystem::path& actual_dir,
                                const CompareTolerance& tol, int jobs);

}  // namespace uavform::verify
