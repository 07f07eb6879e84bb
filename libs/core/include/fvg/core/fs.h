#pragma once
// File system helpers. Atomic outputs: everything is written to a temporary sibling and renamed
// into place, so a crash or an error never leaves a half-written file under the final name.
// Inputs: only regular files are read (a FIFO or a device would block or never end), and their
// size is checked against a limit before anything is allocated.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>

namespace fvg {

struct Limit;  // fvg/core/limits.h

// Writes `contents` to `path` atomically (temporary file in the same folder, then rename).
void WriteFileAtomic(const std::filesystem::path& path, std::string_view contents);

// Calls `write(tmp_path)` with a temporary path carrying the same extension as `path`
// (libraries that choose a format by extension need it), then renames it to `path`.
// On an exception the temporary is removed and the exception propagates.
void WriteAtomically(const std::filesystem::path& path,
                     const std::function<void(const std::filesystem::path& tmp_path)>& write);

// Throws fvg::Error naming `path` unless it is (a symbolic link to) a regular file: "file not
// found", "is a folder", "is not a regular file (a FIFO, device or socket)". Returns its size.
std::uint64_t RequireRegularFile(const std::filesystem::path& path);

// Reads a whole regular file of at most `limit` bytes (default limits::kFileBytes); throws
// fvg::Error naming the file when it cannot (missing, not a regular file, too large, unreadable).
std::string ReadFile(const std::filesystem::path& path);
std::string ReadFile(const std::filesystem::path& path, const Limit& limit);

// Creates the folder (and parents); throws fvg::Error naming it when it cannot.
void EnsureDirectory(const std::filesystem::path& dir);

// Puts a hard link to `from` at `to` (or a copy when linking fails: another file system, or
// `copy_only`), through a temporary name and a rename, so `to` is whole or absent.
void LinkOrCopyFile(const std::filesystem::path& from, const std::filesystem::path& to, bool copy_only = false);

// True when `relative` is a non-empty relative path that stays inside the folder it is relative
// to: not absolute, no ".." component, no NUL or control character. Else false and `why`.
bool IsConfinedRelativePath(const std::string& relative, std::string* why = nullptr);
// True when `name` can be used as one file name component: non-empty, no '/' or '\\', not "."
// or "..", no NUL or control character, at most 200 bytes. Else false and `why`.
bool IsPlainFileName(const std::string& name, std::string* why = nullptr);

}  // namespace fvg
