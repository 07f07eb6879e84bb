#pragma once
// Atomic outputs: everything is written to a temporary sibling and renamed into place, so a
// crash or an error never leaves a half-written file under the final name.
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>

namespace fvg {

// Writes `contents` to `path` atomically (temporary file in the same folder, then rename).
void WriteFileAtomic(const std::filesystem::path& path, std::string_view contents);

// Calls `write(tmp_path)` with a temporary path carrying the same extension as `path`
// (libraries that choose a format by extension need it), then renames it to `path`.
// On an exception the temporary is removed and the exception propagates.
void WriteAtomically(const std::filesystem::path& path,
                     const std::function<void(const std::filesystem::path& tmp_path)>& write);

// Reads a whole file; throws fvg::Error naming the file when it cannot.
std::string ReadFile(const std::filesystem::path& path);

// Creates the folder (and parents); throws fvg::Error naming it when it cannot.
void EnsureDirectory(const std::filesystem::path& dir);

}  // namespace fvg
