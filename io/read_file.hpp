#pragma once
/// Reading files uavform is given: whether a path can be read as a file at
/// all, and reading a small file (study.json, study.resolved.json, the
/// shards' meta files) as a whole.

#include <filesystem>
#include <string>
#include <string_view>

namespace uavform::io {

/// Why `path` cannot be read as a file, asked before opening it: "it is a
/// folder, not a file", or "it is not a regular file (a FIFO, socket or
/// device)", which would block in open() or never end. Empty for a regular
/// file, a link to one, or nothing at all (opening it then says why).
std::string WhyNotAFile(const std::filesystem::path& path);

/// The bytes of the file. `what` names it in messages: "PATH: cannot read
/// WHAT: REASON" ("scene file"), or "PATH: cannot read: REASON" when empty.
/// Throws that as BadInput (exit 2) when it is not a file (WhyNotAFile) or
/// cannot be opened (no such file, no permission), as std::runtime_error
/// when the read fails part-way.
std::string ReadWholeFile(const std::filesystem::path& path, std::string_view what = {});

}  // namespace uavform::io
