#include "fvg/core/output_folder.h"

#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <random>
#include <set>
#include <vector>

#include "fvg/core/error.h"
#include "fvg/core/fs.h"
#include "fvg/core/json.h"
#include "fvg/core/limits.h"

namespace fvg {
namespace fs = std::filesystem;

namespace {

using FileSet = std::set<std::string>;

std::string Errno() { return std::strerror(errno); }

bool Lstat(const fs::path& p, struct stat* st) { return ::lstat(p.c_str(), st) == 0; }

// Every non-folder below `root`, as generic relative paths (symbolic links are not followed).
// `skip` (a direct child of root, may be empty) is left out.
FileSet ListFiles(const fs::path& root, const fs::path& skip = {}) {
  FileSet files;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(root, fs::directory_options::none, ec);
       !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    if (!skip.empty() && it->path() == skip) {
      it.disable_recursion_pending();
      continue;
    }
    if (it->is_directory(ec) && !it->is_symlink(ec)) continue;
    files.insert(it->path().lexically_relative(root).generic_string());
  }
  if (ec) throw Error(root.string() + ": cannot list the folder: " + ec.message());
  return files;
}

// The manifest: for every app, the files its last run wrote here.
std::map<std::string, FileSet> ReadManifest(const fs::path& dir) {
  std::map<std::string, FileSet> owners;
  try {
    const fs::path file = dir / OutputFolder::kManifestName;
    std::error_code ec;
    if (!fs::is_regular_file(file, ec)) return owners;
    const Json j = Json::parse(ReadFile(file, limits::kJsonBytes));
    for (const auto& [app, files] : j.at("apps").items())
      for (const auto& f : files) owners[app].insert(f.get<std::string>());
  } catch (const std::exception&) {
    // A damaged manifest only means nothing is known to be stale: every file is kept.
    owners.clear();
  }
  return owners;
}

std::string ManifestText(const std::map<std::string, FileSet>& owners) {
  Json apps = Json::object();
  for (const auto& [app, files] : owners)
    if (!files.empty()) apps[app] = Json(std::vector<std::string>(files.begin(), files.end()));
  const Json j = {{"format", "fvg-outputs"},
                  {"version", 1},
                  {"about", "the files each fvg app wrote into this folder; its next run here replaces them"},
                  {"apps", apps}};
  return j.dump(1) + "\n";
}

// Owners after `owner` wrote `written` and the folder ended up holding `present`.
std::map<std::string, FileSet> UpdatedOwners(std::map<std::string, FileSet> owners, const std::string& owner,
                                             const FileSet& written, const FileSet& present) {
  owners[owner] = written;
  for (auto& [app, files] : owners) {
    if (app == owner) continue;
    FileSet kept;
    for (const auto& f : files)
      if (present.count(f) && !written.count(f)) kept.insert(f);
    files = std::move(kept);
  }
  return owners;
}

// Whether the process's working folder is `dir` or lies inside it (an exchange would leave the
// shell that started us in a deleted folder).
bool HoldsWorkingDirectory(const fs::path& dir) {
  std::error_code ec;
  const fs::path cwd = fs::current_path(ec);
  if (ec) return false;
  const fs::path rel = cwd.lexically_relative(dir);
  return !rel.empty() && *rel.begin() != "..";
}

// ".<name><tag>" (built with append: GCC 12 warns falsely on "." + std::string here).
std::string HiddenSibling(const std::string& name, const std::string& tag) {
  std::string s(".");
  s.append(name).append(tag);
  return s;
}

bool ProcessIsGone(const std::string& pid_text) {
  if (pid_text.empty() || pid_text.find_first_not_of("0123456789") != std::string::npos || pid_text.size() > 9)
    return false;
  const pid_t pid = static_cast<pid_t>(std::stol(pid_text));
  if (pid <= 0) return false;
  if (::kill(pid, 0) != 0) return errno == ESRCH;
  // A killed process not reaped yet (a zombie) is gone too.
  std::ifstream stat("/proc/" + pid_text + "/stat");
  std::string line;
  if (!std::getline(stat, line)) return false;
  const std::size_t paren = line.rfind(')');
  return paren != std::string::npos && paren + 2 < line.size() && line[paren + 2] == 'Z';
}

// Removes the folders "<dir>/<prefix><pid>-*" of processes that are gone.
void RemoveAbandoned(const fs::path& dir, const std::vector<std::string>& prefixes) {
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string file = entry.path().filename().string();
    for (const std::string& prefix : prefixes) {
      if (file.rfind(prefix, 0) != 0) continue;
      const std::string rest = file.substr(prefix.size());
      if (ProcessIsGone(rest.substr(0, rest.find('-')))) fs::remove_all(entry.path(), ec);
    }
  }
}

constexpr const char* kInsideTempPrefix = ".fvg-tmp-";  // in-place runs: hidden inside --out

fs::path MakeUniqueFolder(const fs::path& parent, const std::string& base, mode_t mode) {
  static std::atomic<unsigned> counter{0};
  std::random_device rd;
  for (int attempt = 0; attempt < 100; ++attempt) {
    const fs::path p = parent / (base + std::to_string(::getpid()) + "-" + std::to_string(counter++) + "-" +
                                 std::to_string(rd() % 1000000));
    if (::mkdir(p.c_str(), mode) == 0) return p;
    if (errno != EEXIST) return {};
  }
  errno = EEXIST;
  return {};
}

mode_t CurrentUmask() {
  const mode_t mask = ::umask(0);
  ::umask(mask);
  return mask;
}

// Puts `from` (a file or symbolic link of the old folder) at `to` in the new one.
void Carry(const fs::path& from, const fs::path& to, const struct stat& st) {
  std::error_code ec;
  fs::create_directories(to.parent_path(), ec);
  if (S_ISLNK(st.st_mode)) {
    fs::copy_symlink(from, to, ec);
  } else {
    fs::create_hard_link(from, to, ec);
    if (ec && S_ISREG(st.st_mode)) fs::copy_file(from, to, ec);
  }
  if (ec) throw Error(to.string() + ": cannot keep " + from.string() + " in the new output folder: " + ec.message());
}

}  // namespace

OutputFolder::OutputFolder(const fs::path& final_dir, std::string owner) : owner_(std::move(owner)) {
  Require(!final_dir.empty(), "no output folder given (--out)");
  std::error_code ec;
  fs::path target = fs::absolute(final_dir, ec).lexically_normal();
  if (ec) throw Error(final_dir.string() + ": cannot resolve the output folder: " + ec.message());
  if (target.filename().empty()) target = target.parent_path();  // "out/" -> "out"
  if (fs::is_symlink(target, ec)) {  // a link to a folder: the folder is what is replaced
    target = fs::canonical(target, ec);
    if (ec) throw Error(final_dir.string() + ": cannot resolve the link: " + ec.message());
  }
  Require(target.has_parent_path() && target != target.root_path(),
          final_dir.string() + ": cannot be the output folder (the file system root or unresolvable)");
  final_ = target;
  const fs::path parent = final_.parent_path();
  const std::string name = final_.filename().string();
  struct stat st;
  const bool exists = Lstat(final_, &st);
  if (exists && !S_ISDIR(st.st_mode)) throw Error(final_dir.string() + ": exists and is not a folder");
  EnsureDirectory(parent);
  RemoveAbandoned(parent, {HiddenSibling(name, ".fvg-tmp-"), HiddenSibling(name, ".fvg-old-")});
  if (exists) RemoveAbandoned(final_, {kInsideTempPrefix});

  // A mount point (or the working folder) cannot be exchanged: the run writes into a hidden
  // folder inside it and Commit() moves the files over one by one.
  struct stat parent_st;
  const bool in_place = exists && (!Lstat(parent, &parent_st) || parent_st.st_dev != st.st_dev ||
                                   HoldsWorkingDirectory(final_));
  const mode_t mode = exists ? (st.st_mode & 07777) : (0777 & ~CurrentUmask());
  temp_ = in_place ? MakeUniqueFolder(final_, kInsideTempPrefix, 0700) : MakeUniqueFolder(parent, HiddenSibling(name, ".fvg-tmp-"), 0700);
  if (temp_.empty())
    throw Error(final_dir.string() + ": cannot create a temporary folder beside it (" + Errno() +
                "); is " + (in_place ? final_ : parent).string() + " writable?");
  if (!in_place) ::chmod(temp_.c_str(), mode);
}

OutputFolder::~OutputFolder() {
  if (committed_ || temp_.empty()) return;
  std::error_code ec;
  fs::remove_all(temp_, ec);
}

void OutputFolder::Commit() {
  Require(!committed_, final_.string() + ": output folder committed twice");
  const FileSet written = ListFiles(temp_);
  const bool in_place = temp_.parent_path() == final_;
  std::error_code ec;
  struct stat st;

  if (in_place) {
    // Move the new files over, then remove the stale ones of this app's previous run.
    auto owners = ReadManifest(final_);
    const FileSet stale = owners[owner_];
    for (const auto& rel : written) {
      const fs::path to = final_ / rel;
      for (fs::path dir = to.parent_path(); dir != final_; dir = dir.parent_path())
        if (Lstat(dir, &st) && !S_ISDIR(st.st_mode)) fs::remove(dir, ec);
      fs::create_directories(to.parent_path(), ec);
      if (Lstat(to, &st) && S_ISDIR(st.st_mode)) fs::remove_all(to, ec);
      fs::rename(temp_ / rel, to, ec);
      if (ec) throw Error(to.string() + ": cannot move the output into place: " + ec.message());
    }
    for (const auto& rel : stale)
      if (!written.count(rel) && Lstat(final_ / rel, &st) && !S_ISDIR(st.st_mode)) fs::remove(final_ / rel, ec);
    fs::remove_all(temp_, ec);
    WriteFileAtomic(final_ / kManifestName, ManifestText(UpdatedOwners(owners, owner_, written, ListFiles(final_))));
    committed_ = true;
    return;
  }

  if (!Lstat(final_, &st)) {
    WriteFileAtomic(temp_ / kManifestName, ManifestText(UpdatedOwners({}, owner_, written, written)));
    if (::rename(temp_.c_str(), final_.c_str()) == 0) {
      committed_ = true;
      return;
    }
    if (errno != EEXIST && errno != ENOTEMPTY)
      throw Error(final_.string() + ": cannot move the finished output folder into place: " + Errno());
    fs::remove(temp_ / kManifestName, ec);  // created meanwhile by another run: carry it over
    if (!Lstat(final_, &st)) throw Error(final_.string() + ": cannot move the finished output folder into place");
  }
  if (!S_ISDIR(st.st_mode)) throw Error(final_.string() + ": exists and is not a folder");

  // Carry over what the existing folder holds, except this app's earlier outputs.
  auto owners = ReadManifest(final_);
  const FileSet stale = owners[owner_];
  const double max_carried = limits::kCarriedFiles.Value();
  double carried = 0;
  FileSet present = written;
  for (auto it = fs::recursive_directory_iterator(final_, fs::directory_options::none, ec);
       !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    const fs::path& from = it->path();
    const std::string rel = from.lexically_relative(final_).generic_string();
    const fs::path to = temp_ / rel;
    struct stat entry, existing;
    if (!Lstat(from, &entry)) continue;
    if (it.depth() == 0 && rel.rfind(kInsideTempPrefix, 0) == 0) {  // another run's, inside --out
      it.disable_recursion_pending();
      continue;
    }
    const bool taken = Lstat(to, &existing);
    if (S_ISDIR(entry.st_mode)) {
      if (entry.st_dev != st.st_dev)
        throw Error(final_.string() + ": holds a mount point (" + rel + "); choose another --out folder");
      if (taken && !S_ISDIR(existing.st_mode)) {  // the new run wrote a file of that name
        it.disable_recursion_pending();
        continue;
      }
      if (fs::is_empty(from, ec)) fs::create_directories(to, ec);
      continue;
    }
    if (rel == kManifestName || taken || written.count(rel) || stale.count(rel)) continue;
    if (++carried > max_carried)
      throw Error(final_.string() + ": the existing folder holds too many files to keep: " +
                  limits::kCarriedFiles.Message(carried) + "; choose a new or empty --out folder");
    Carry(from, to, entry);
    present.insert(rel);
  }
  if (ec) throw Error(final_.string() + ": cannot list the existing output folder: " + ec.message());
  WriteFileAtomic(temp_ / kManifestName, ManifestText(UpdatedOwners(owners, owner_, written, present)));
  ::chmod(temp_.c_str(), st.st_mode & 07777);

  // Exchange the two folders in one step; where the file system cannot, two renames.
  if (::renameat2(AT_FDCWD, temp_.c_str(), AT_FDCWD, final_.c_str(), RENAME_EXCHANGE) == 0) {
    committed_ = true;
    fs::remove_all(temp_, ec);  // now the old folder
    return;
  }
  const fs::path old = MakeUniqueFolder(final_.parent_path(), HiddenSibling(final_.filename().string(), ".fvg-old-"), 0700);
  if (old.empty() || ::rename(final_.c_str(), old.c_str()) != 0)
    throw Error(final_.string() + ": cannot replace the existing output folder: " + Errno());
  if (::rename(temp_.c_str(), final_.c_str()) != 0) {
    const std::string why = Errno();
    ::rename(old.c_str(), final_.c_str());
    throw Error(final_.string() + ": cannot move the finished output folder into place: " + why);
  }
  committed_ = true;
  fs::remove_all(old, ec);
}

}  // namespace fvg
