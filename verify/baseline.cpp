#include "verify/baseline.hpp"

#include <algorithm>
#include <stdexcept>

#include "io/atomic_write.hpp"

namespace uavform::verify {
namespace {

namespace fs = std::filesystem;

void CopyInto(const fs::path& from, const fs::path& to) {
  std::error_code ec;
  fs::create_directories(to.parent_path(), ec);
  if (ec) throw std::runtime_error("cannot create " + to.parent_path().string() + ": " + ec.message());
  io::WriteAtomically(to, "snapshot --update (" + to.string() + ")", [&](const fs::path& tmp) {
    fs::copy_file(from, tmp, fs::copy_options::overwrite_existing, ec);
    if (ec) throw std::runtime_error("cannot copy " + from.string() + ": " + ec.message());
  });
}

bool Contains(const std::vector<std::string>& v, const std::string& s) { return std::find(v.begin(), v.end(), s) != v.end(); }

// What happens to image p, rendered now; pair is its comparison with the
// old baseline (null when there was none).
ImageUpdate UpdateOf(const std::string& p, const ImagePair* pair) {
  if (!pair || pair->status == ImageStatus::kExtra) return {ImageChange::kAdded, p, {}};
  if (pair->status == ImageStatus::kDiffering) {
    return {ImageChange::kChanged, p, FailureReason(*pair, "the baseline", "this run")};
  }
  if (pair->result.identical) return {ImageChange::kUnchanged, p, {}};
  return {ImageChange::kChangedWithin, p, pair->result.Figures()};
}

}  // namespace

Baseline FindBaseline(const fs::path& dir, bool update) {
  std::error_code ec;
  const fs::file_status st = fs::status(dir, ec);
  const std::string where = "--baseline " + dir.string();
  if (fs::exists(st) && !fs::is_directory(st)) throw BadInput(where + ": is a file, not a folder");
  Baseline b;
  b.dir = dir;
  if (fs::exists(dir / kManifestName, ec)) {
    b.manifest = ReadManifest(dir / kManifestName);
    b.exists = true;
    return b;
  }
  if (!update) {
    if (!fs::exists(st)) throw BadInput(where + ": no such folder; run with --update to create the baseline");
    throw BadInput(where + ": no snapshot.json, so no baseline there yet; run with --update to create it");
  }
  if (fs::exists(st) && !fs::is_empty(dir, ec)) {
    throw BadInput(where + ": holds other files but no snapshot.json; --update writes a baseline only into a new or "
                           "empty folder or over an earlier baseline");
  }
  return b;
}

void RemoveListedImages(const fs::path& dir, const std::vector<std::string>& keep) {
  std::error_code ec;
  if (!fs::exists(dir / kManifestName, ec)) return;
  try {
    for (const std::string& p : ReadManifest(dir / kManifestName).images) {
      if (!Contains(keep, p)) fs::remove(dir / p, ec);
    }
  } catch (const BadInput&) {
    // An unreadable manifest in an output folder: it is overwritten next.
  }
}

BaselineCheck Check(const Baseline& baseline, const SnapshotManifest& now, const fs::path& fresh_dir,
                    const std::vector<std::string>& images, const CompareTolerance& tol, int jobs) {
  BaselineCheck c;
  c.comparison = ComparePngSets(baseline.dir, ListPngFiles(baseline.dir), fresh_dir, images, tol, jobs);
  c.notes = ManifestNotes(baseline.manifest, now);
  return c;
}

int BaselineUpdate::Count(ImageChange c) const {
  return static_cast<int>(std::count_if(images.begin(), images.end(), [c](const ImageUpdate& u) { return u.change == c; }));
}

BaselineUpdate PlanUpdate(const Baseline& baseline, const SnapshotManifest& now, const fs::path& fresh_dir,
                          const std::vector<std::string>& images, const CompareTolerance& tol, int jobs) {
  BaselineUpdate u;
  u.baseline_dir = baseline.dir;
  u.fresh_dir = fresh_dir;
  u.baseline_existed = baseline.exists;
  u.manifest = now;
  if (baseline.exists) {
    u.before = ComparePngSets(baseline.dir, ListPngFiles(baseline.dir), fresh_dir, images, tol, jobs);
    u.notes = ManifestNotes(baseline.manifest, now);
  }
  for (const std::string& p : images) {
    const auto pair = std::find_if(u.before.images.begin(), u.before.images.end(), [&](const ImagePair& q) { return q.path == p; });
    u.images.push_back(UpdateOf(p, pair == u.before.images.end() ? nullptr : &*pair));
  }
  for (const ImagePair& q : u.before.images) {
    if (q.status != ImageStatus::kMissing) continue;
    u.images.push_back({Contains(baseline.manifest.images, q.path) ? ImageChange::kRemoved : ImageChange::kKept, q.path, {}});
  }
  return u;
}

void ApplyUpdate(const BaselineUpdate& plan) {
  for (const ImageUpdate& i : plan.images) {
    const fs::path target = plan.baseline_dir / i.path;
    switch (i.change) {
      case ImageChange::kAdded:
      case ImageChange::kChanged:
      case ImageChange::kChangedWithin: CopyInto(plan.fresh_dir / i.path, target); break;
      case ImageChange::kRemoved: {
        std::error_code ec;
        fs::remove(target, ec);
        if (ec) throw std::runtime_error("snapshot --update: cannot remove " + target.string() + ": " + ec.message());
        fs::remove(target.parent_path(), ec);  // only if now empty
        break;
      }
      case ImageChange::kUnchanged:
      case ImageChange::kKept: break;
    }
  }
  io::WriteFileAtomic(plan.baseline_dir / kManifestName, ManifestJson(plan.manifest), "snapshot --update");
}

}  // namespace uavform::verify
