#include "verify/folder_compare.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <exception>
#include <thread>

#include "image/png_io.hpp"

namespace uavform::verify {

using image::RgbImage;
using image::ReadPng;
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

bool IsPngName(const std::string& name) {
  if (name.size() < 4) return false;
  std::string ext = name.substr(name.size() - 4);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".png";
}

std::string Size(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

double Since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Reads and compares one pair present on both sides.
void ComparePair(const fs::path& expected, const fs::path& actual, const CompareTolerance& tol, ImagePair& p) {
  const auto t0 = Clock::now();
  const RgbImage e = ReadPng(expected), a = ReadPng(actual);
  p.expected_width = e.width, p.expected_height = e.height;
  p.actual_width = a.width, p.actual_height = a.height;
  p.result = CompareImages(a, e, tol);
  p.status = p.result.match ? ImageStatus::kMatching : ImageStatus::kDiffering;
  if (!p.result.match && p.result.same_size) p.close_up = FailureCloseUp(a, e, tol);
  p.seconds = Since(t0);
}

}  // namespace

const char* ToString(ImageStatus s) {
  switch (s) {
    case ImageStatus::kMatching: return "matching";
    case ImageStatus::kDiffering: return "differing";
    case ImageStatus::kMissing: return "missing";
    case ImageStatus::kExtra: return "extra";
  }
  return "?";
}

std::string FolderComparison::Summary() const {
  char buf[200];
  std::snprintf(buf, sizeof buf, "%zu image%s: %d matching (%d bit-identical), %d differing, %d missing, %d extra",
                images.size(), images.size() == 1 ? "" : "s", matching, identical, differing, missing, extra);
  return buf;
}

std::string FailureReason(const ImagePair& p, const std::string& expected_label, const std::string& actual_label) {
  switch (p.status) {
    case ImageStatus::kMissing: return "in " + expected_label + ", not in " + actual_label;
    case ImageStatus::kExtra: return "in " + actual_label + ", not in " + expected_label;
    case ImageStatus::kDiffering:
      if (!p.result.same_size) {
        return Size(p.expected_width, p.expected_height) + " in " + expected_label + ", " +
               Size(p.actual_width, p.actual_height) + " in " + actual_label;
      }
      return p.result.Figures();
    case ImageStatus::kMatching: return p.result.Figures();
  }
  return {};
}

std::vector<std::string> FolderComparison::FailureLines(const std::string& expected_label,
                                                        const std::string& actual_label) const {
  std::vector<std::string> lines;
  for (const ImagePair& p : images) {
    const char* word = p.status == ImageStatus::kDiffering ? "differs  "
                       : p.status == ImageStatus::kMissing ? "missing  "
                       : p.status == ImageStatus::kExtra   ? "extra    "
                                                           : nullptr;
    if (word) lines.push_back(word + p.path + ": " + FailureReason(p, expected_label, actual_label));
  }
  return lines;
}

std::vector<std::string> ListPngFiles(const fs::path& dir) {
  std::error_code ec;
  const fs::file_status st = fs::status(dir, ec);
  if (!fs::exists(st)) throw ImageReadError(dir.string() + ": no such folder");
  if (!fs::is_directory(st)) throw ImageReadError(dir.string() + ": is a file, not a folder");
  std::vector<std::string> out;
  fs::recursive_directory_iterator it(dir, ec), end;
  if (ec) throw ImageReadError(dir.string() + ": cannot read the folder: " + ec.message());
  for (; it != end; it.increment(ec)) {
    if (ec) throw ImageReadError(dir.string() + ": cannot read the folder: " + ec.message());
    const std::string name = it->path().filename().string();
    if (!name.empty() && name[0] == '.') {
      if (it->is_directory(ec)) it.disable_recursion_pending();
      continue;
    }
    // A *.png that is a FIFO or device is listed too: reading it says what
    // it is. A folder named *.png is searched like any other folder (and
    // ComparePngSets pairs it with an image of that name in the other one).
    // The path as listed, not as resolved: a link to a PNG elsewhere is
    // listed under its own name.
    if (IsPngName(name) && !it->is_directory(ec)) out.push_back(it->path().lexically_relative(dir).generic_string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

FolderComparison ComparePngSets(const fs::path& expected_dir, const std::vector<std::string>& expected,
                                const fs::path& actual_dir, const std::vector<std::string>& actual,
                                const CompareTolerance& tol, int jobs) {
  const auto t0 = Clock::now();
  FolderComparison c;
  c.expected_dir = expected_dir;
  c.actual_dir = actual_dir;
  c.tolerance = tol;
  std::vector<std::string> e = expected, a = actual;
  std::sort(e.begin(), e.end());
  std::sort(a.begin(), a.end());
  // Merge the two sorted lists.
  size_t i = 0, j = 0;
  while (i < e.size() || j < a.size()) {
    ImagePair p;
    std::error_code ec;
    // An image whose name is a folder on the other side is a pair that
    // cannot be read (ReadPng says it is a folder), not a missing image.
    if (j == a.size() || (i < e.size() && e[i] < a[j])) {
      p.path = e[i++];
      if (!fs::is_directory(actual_dir / p.path, ec)) p.status = ImageStatus::kMissing;
    } else if (i == e.size() || a[j] < e[i]) {
      p.path = a[j++];
      if (!fs::is_directory(expected_dir / p.path, ec)) p.status = ImageStatus::kExtra;
    } else {
      p.path = e[i++];
      ++j;
    }
    c.images.push_back(std::move(p));
  }
  std::vector<size_t> both;
  for (size_t k = 0; k < c.images.size(); ++k) {
    const ImageStatus s = c.images[k].status;
    if (s != ImageStatus::kMissing && s != ImageStatus::kExtra) both.push_back(k);
  }
  // Each worker takes the next pair; errors are kept per pair so that the one
  // reported (the first in path order) does not depend on the scheduling.
  std::vector<std::exception_ptr> errors(both.size());
  std::atomic<size_t> next{0};
  auto work = [&] {
    for (size_t n; (n = next++) < both.size();) {
      ImagePair& p = c.images[both[n]];
      try {
        ComparePair(expected_dir / p.path, actual_dir / p.path, tol, p);
      } catch (...) {
        errors[n] = std::current_exception();
      }
    }
  };
  const int threads = std::clamp<int>(jobs, 1, static_cast<int>(std::max<size_t>(both.size(), 1)));
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  for (const auto& err : errors) {
    if (err) std::rethrow_exception(err);
  }
  for (const ImagePair& p : c.images) {
    switch (p.status) {
      case ImageStatus::kMatching:
        ++c.matching;
        c.identical += p.result.identical;
        break;
      case ImageStatus::kDiffering: ++c.differing; break;
      case ImageStatus::kMissing: ++c.missing; break;
      case ImageStatus::kExtra: ++c.extra; break;
    }
  }
  c.seconds = Since(t0);
  return c;
}

FolderComparison CompareFolders(const fs::path& expected_dir, const fs::path& actual_dir, const CompareTolerance& tol,
                                int jobs) {
  return ComparePngSets(expected_dir, ListPngFiles(expected_dir), actual_dir, ListPngFiles(actual_dir), tol, jobs);
}

}  // namespace uavform::verify
