#pragma once
/// The data files uavform ships beside its binary (the studies of studies/,
/// the scenes of scenes/ and the meshes of assets/), found without the source
/// tree: nothing of the build machine's paths is compiled in. The places, in
/// the order they are searched:
///
///  1. `$UAVFORM_DATA_DIR`, when set and not empty;
///  2. `<exe>/../share/uavform`, where `cmake --install` and the Debian
///     package put them (`<exe>` is the running binary's folder, from
///     /proc/self/exe, so a moved prefix still works);
///  3. `<exe>/share/uavform` when `<exe>` is a build folder (it holds
///     CMakeCache.txt): CMake links it to the source tree, so the binary of
///     a build runs from there.
///
/// The shipped scenes and the aircraft mesh are also compiled in
/// (sim/builtin_scenes.hpp, render/mesh.hpp): a lone binary simulates and
/// renders. The font comes from Debian (fonts-dejavu-core).

#include <filesystem>
#include <optional>
#include <string_view>
#include <vector>

namespace uavform::io {

/// The places above that apply here, in order (whether they exist or not).
std::vector<std::filesystem::path> DataDirs();

/// The first `<place>/relative` that exists, or nothing.
std::optional<std::filesystem::path> LookUpDataFile(const std::filesystem::path& relative);

/// The first `<place>/relative` that exists. Throws BadInput (exit 2), one
/// line naming every place looked in, absolute: "no WHAT RELATIVE: looked
/// in $UAVFORM_DATA_DIR (not set), /opt/x/share/uavform"; a variable that
/// names no folder says so ("$UAVFORM_DATA_DIR=/x/y (not a folder)").
std::filesystem::path FindDataFile(const std::filesystem::path& relative, std::string_view what);

}  // namespace uavform::io
