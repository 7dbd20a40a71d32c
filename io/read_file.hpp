#pragma once
/// Reading a whole file into memory, for the small files uavform reads as a
/// whole (study.json, study.resolved.json, the shards' meta files).

#include <filesystem>
#include <string>

namespace uavform::io {

/// The bytes of the file. Throws std::runtime_error "PATH: cannot read:
/// REASON" when it cannot be opened.
std::string ReadWholeFile(const std::filesystem::path& path);

}  // namespace uavform::io
