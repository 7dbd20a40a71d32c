#pragma once
/// @file atomic_write.hpp
/// Every file uavform writes (run outputs, frames, stills, videos, figures,
/// reports) is written under a temporary name beside its destination and
/// renamed into place, so a reader never sees half a file and a failed write
/// leaves nothing behind. std::filesystem::rename is atomic within one file
/// system (POSIX rename(2)), and the temporary sits in the same folder.

#include <filesystem>
#include <functional>
#include <string>
#include <string_view>

namespace uavform::io {

/// The temporary name for path: DIR/.STEM.tmp.EXT (the extension is kept,
/// for writers that choose a format by it, such as ffmpeg).
std::filesystem::path TemporaryPathFor(const std::filesystem::path& path);

/// Calls write(tmp) with tmp = TemporaryPathFor(path), then renames tmp to
/// path. If write throws, or leaves no file, or the rename fails, tmp is
/// removed and a std::runtime_error names `who`, the file and the reason;
/// an existing file at path is left as it was.
void WriteAtomically(const std::filesystem::path& path, std::string_view who,
                     const std::function<void(const std::filesystem::path& tmp)>& write);

/// WriteAtomically for a file whose whole content is text.
void WriteFileAtomic(const std::filesystem::path& path, std::string_view text, std::string_view who = "WriteFileAtomic()");

}  // namespace uavform::io
