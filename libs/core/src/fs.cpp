#include "fvg/core/fs.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <fstream>

#include "fvg/core/error.h"
#include "fvg/core/limits.h"

namespace fvg {
namespace fs = std::filesystem;

namespace {
// Temporary sibling "name.tmp-<pid>-<n>.ext" (same folder, so rename is atomic on POSIX).
fs::path TemporarySibling(const fs::path& path) {
  static std::atomic<unsigned> counter{0};
  const std::string stem = path.stem().string();
  const std::string tag = ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
  return path.parent_path() / (stem + tag + path.extension().string());
}

// Closes a file descriptor on scope exit.
struct FileDescriptor {
  int fd = -1;
  ~FileDescriptor() {
    if (fd >= 0) ::close(fd);
  }
};
}  // namespace

void WriteAtomically(const fs::path& path, const std::function<void(const fs::path&)>& write) {
  if (!path.parent_path().empty()) EnsureDirectory(path.parent_path());
  const fs::path tmp = TemporarySibling(path);
  try {
    write(tmp);
    std::error_code ec;
    fs::rename(tmp, path, ec);
    if (ec) throw Error(path.string() + ": cannot move the finished output into place: " + ec.message());
  } catch (...) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
}

void WriteFileAtomic(const fs::path& path, std::string_view contents) {
  WriteAtomically(path, [&](const fs::path& tmp) {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw Error(path.string() + ": cannot open for writing");
    out.write(contents.data(), static_cast<std::streamsize>(contents.size()));
    out.flush();
    if (!out) throw Error(path.string() + ": write failed (disk full?)");
  });
}

std::uint64_t RequireRegularFile(const fs::path& path) {
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) {
    if (errno == ENOENT || errno == ENOTDIR) throw Error(path.string() + ": file not found");
    throw Error(path.string() + ": cannot access: " + std::strerror(errno));
  }
  if (S_ISDIR(st.st_mode)) throw Error(path.string() + ": is a folder, expected a file");
  if (!S_ISREG(st.st_mode))
    throw Error(path.string() + ": is not a regular file (a FIFO, device or socket); only regular files are read");
  return static_cast<std::uint64_t>(st.st_size);
}

std::string ReadFile(const fs::path& path) { return ReadFile(path, limits::kFileBytes); }

std::string ReadFile(const fs::path& path, const Limit& limit) {
  RequireRegularFile(path);
  // O_NONBLOCK: should the path have been replaced by a FIFO since the check, open() must not
  // wait for a writer; fstat() then tells what was opened.
  FileDescriptor file;
  file.fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (file.fd < 0) throw Error(path.string() + ": cannot open for reading: " + std::strerror(errno));
  struct stat st;
  if (::fstat(file.fd, &st) != 0 || !S_ISREG(st.st_mode))
    throw Error(path.string() + ": is not a regular file (a FIFO, device or socket); only regular files are read");
  const auto size = static_cast<std::uint64_t>(st.st_size);
  if (!limit.Allows(static_cast<double>(size)))
    throw Error(path.string() + ": " + limit.Message(static_cast<double>(size)));
  std::string contents(static_cast<std::size_t>(size), '\0');
  std::size_t done = 0;
  while (done < contents.size()) {
    const ssize_t n = ::read(file.fd, contents.data() + done, contents.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw Error(path.string() + ": read error: " + std::strerror(errno));
    if (n == 0) break;  // shrank while reading
    done += static_cast<std::size_t>(n);
  }
  contents.resize(done);
  return contents;
}

void EnsureDirectory(const fs::path& dir) {
  std::error_code ec;
  if (fs::is_directory(dir, ec)) return;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) throw Error(dir.string() + ": cannot create folder: " + ec.message());
}

void LinkOrCopyFile(const fs::path& from, const fs::path& to, bool copy_only) {
  RequireRegularFile(from);
  if (!to.parent_path().empty()) EnsureDirectory(to.parent_path());
  const fs::path tmp = TemporarySibling(to);
  std::error_code ec;
  bool done = false;
  if (!copy_only) {
    fs::create_hard_link(from, tmp, ec);
    done = !ec;
  }
  if (!done) {
    fs::copy_file(from, tmp, fs::copy_options::overwrite_existing, ec);
    if (ec) {
      fs::remove(tmp, ec);
      throw Error(to.string() + ": cannot copy " + from.string() + ": " + ec.message());
    }
  }
  fs::rename(tmp, to, ec);
  if (ec) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    throw Error(to.string() + ": cannot write: " + ec.message());
  }
}

namespace {
bool HasControlCharacter(const std::string& s) {
  for (unsigned char c : s)
    if (c < 0x20 || c == 0x7f) return true;
  return false;
}
}  // namespace

bool IsConfinedRelativePath(const std::string& relative, std::string* why) {
  const auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (relative.empty()) return fail("is empty");
  if (HasControlCharacter(relative)) return fail("holds a control character");
  const fs::path p(relative);
  if (p.is_absolute() || relative.front() == '/') return fail("is absolute");
  for (const auto& part : p)
    if (part == "..") return fail("climbs out with '..'");
  if (p.filename().empty() || p.filename() == ".") return fail("names a folder, not a file");
  return true;
}

bool IsPlainFileName(const std::string& name, std::string* why) {
  const auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (name.empty()) return fail("is empty");
  if (name == "." || name == "..") return fail("is '.' or '..'");
  if (name.find('/') != std::string::npos || name.find('\\') != std::string::npos)
    return fail("holds a path separator");
  if (HasControlCharacter(name)) return fail("holds a control character");
  if (name.size() > 200) return fail("is longer than 200 bytes");
  return true;
}

}  // namespace fvg
