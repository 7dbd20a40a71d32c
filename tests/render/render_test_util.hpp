#pragma once
// Helpers for renderer tests: hand-made run folders and snapshot comparison.

#include <Eigen/Geometry>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "render/frame_renderer.hpp"
#include "verify/image_compare.hpp"
#include "verify/snapshot_manifest.hpp"
#include "image/png_io.hpp"
#include "../test_files.hpp"

namespace uavform::render {

// Render tests check pictures with the image-checking layer.
using image::PngFilter;
using image::ReadPng;
using image::RgbImage;
using image::WritePng;
using verify::CompareImages;
using verify::CompareResult;
using verify::CompareTolerance;
using verify::DiffImage;
using verify::FileFnv1a64;

}  // namespace uavform::render

namespace uavform::render::test {

namespace fs = std::filesystem;

/// A fresh folder removed when the test ends (the one helper of all tests).
using ::uavform::test::TempDir;

struct HandUav {
  std::string id;
  bool leader;
  int slot;
  // Position at t = 0, velocity (m/s), constant attitude.
  Eigen::Vector3d p0, v;
  double gamma, psi, alpha, sigma;
};

/// What else a hand-made run folder holds.
struct HandRunExtras {
  Eigen::Vector3d frame_velocity_mps{30, 0, 0};  ///< summary.json's relative_frame velocity
  std::string scene = "snapshot";
  std::optional<double> t_converged_s;           ///< summary.json's t_converged_s
  bool w_csv = false;  ///< w.csv with w = [300, 200, 100] (1 - t/2 s)^2 m^2
  std::optional<Eigen::Vector3d> wind_mps;       ///< trajectory.csv's wind_* columns, the same at every UAV and time
};

/// Writes trajectory.csv (2 s at 10 Hz, straight lines) and a summary.json
/// with the slots into dir.
inline void WriteHandRun(const fs::path& dir, const std::vector<HandUav>& uavs,
                         const std::vector<Eigen::Vector3d>& slots = {}, const HandRunExtras& extras = {}) {
  std::ofstream f(dir / "trajectory.csv");
  f << "t_s,uav,role,slot,x_m,y_m,z_m,V_mps,gamma_rad,psi_rad,thrust_N,alpha_rad,sigma_rad,"
       "dvx_raw_mps,dvy_raw_mps,dvz_raw_mps,dvx_cmd_mps,dvy_cmd_mps,dvz_cmd_mps"
    << (extras.wind_mps ? ",wind_x_mps,wind_y_mps,wind_z_mps" : "") << "\n";
  for (int k = 0; k <= 20; ++k) {
    const double t = 0.1 * k;
    for (const auto& u : uavs) {
      const Eigen::Vector3d p = u.p0 + t * u.v;
      f << t << "," << u.id << "," << (u.leader ? "leader" : "follower") << "," << u.slot << "," << p.x() << ","
        << p.y() << "," << p.z() << "," << u.v.norm() << "," << u.gamma << "," << u.psi << ",70," << u.alpha << ","
        << u.sigma << ",0,0,0,0,0,0";
      if (extras.wind_mps) f << "," << extras.wind_mps->x() << "," << extras.wind_mps->y() << "," << extras.wind_mps->z();
      f << "\n";
    }
  }
  {
    // Always written, so that the title ("snapshot") does not depend on the folder name.
    std::ofstream s(dir / "summary.json");
    s << "{\"scene\": \"" << extras.scene << "\", \"slots_m\": [";
    for (size_t i = 0; i < slots.size(); ++i) {
      s << (i ? "," : "") << "[" << slots[i].x() << "," << slots[i].y() << "," << slots[i].z() << "]";
    }
    const Eigen::Vector3d& v = extras.frame_velocity_mps;
    s << "], \"relative_frame\": {\"origin_m\": [0, 0, 0], \"velocity_mps\": [" << v.x() << ", " << v.y() << ", " << v.z()
      << "]}, \"airframe\": {\"length_m\": 3.048, \"semi_span_m\": 1.829}, \"converged_w_m2\": 1.0, \"t_converged_s\": ";
    if (extras.t_converged_s) {
      s << *extras.t_converged_s;
    } else {
      s << "null";
    }
    s << "}\n";
  }
  if (extras.w_csv) {
    std::ofstream w(dir / "w.csv");
    w << "t_s,wx_m2,wy_m2,wz_m2\n";
    for (int k = 0; k <= 20; ++k) {
      const double t = 0.1 * k, d = (1 - t / 2) * (1 - t / 2);
      w << t << "," << 300 * d << "," << 200 * d << "," << 100 * d << "\n";
    }
  }
}

/// The same UAVs turned by angle_rad about the vertical through the origin:
/// positions, velocities and headings (for checks that a view does not
/// depend on the direction of flight).
inline std::vector<HandUav> Turned(std::vector<HandUav> uavs, double angle_rad) {
  const Eigen::Matrix3d R = Eigen::AngleAxisd(angle_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  for (auto& u : uavs) {
    u.p0 = R * u.p0;
    u.v = R * u.v;
    u.psi += angle_rad;
  }
  return uavs;
}

/// Compares img with tests/render/golden/<name>.png. With
/// UAVFORM_UPDATE_GOLDENS=1 it writes the golden instead. On a mismatch it
/// writes actual, expected, an amplified diff and an HTML page showing the
/// three under build/snapshot_failures/<name>/ and fails with their paths.
void ExpectMatchesGolden(const std::string& name, const RgbImage& img);

struct ExecResult {
  int status = -1;  ///< exit status, or -1 if the program could not start or was killed
  std::string out, err;
};

/// Runs argv[0] (searched on PATH) with argv, without a shell, with extra
/// environment entries ("NAME=value") added to this process's, from the
/// working folder cwd (empty: this one); stdout and stderr are captured
/// through files in scratch_dir.
ExecResult Exec(const std::vector<std::string>& argv, const std::vector<std::string>& env_extra,
                const fs::path& scratch_dir, const fs::path& cwd = {});

/// The snapshot tolerance (documented in tests/render/golden/README.md).
inline CompareTolerance SnapshotTolerance() { return {}; }

}  // namespace uavform::render::test
