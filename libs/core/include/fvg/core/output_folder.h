#pragma once
// Transactional output folder. An app writes everything into a fresh temporary sibling of its
// --out folder; Commit() puts the result in place in one step (an atomic exchange of the two
// folders), so a failed, interrupted or crashed run leaves --out exactly as it was.
//
// When --out already exists, what it holds is kept (hard-linked into the new folder before the
// exchange) except the files the previous run of the same app wrote there: those are replaced
// by this run's, and a file this run did not write again (a stale report) does not survive.
// Which app wrote which file is recorded in --out/.fvg-outputs.json. So --out may equal an input
// folder (fvg-silhouettes --dataset ds --out ds): the input is read from the untouched folder
// while the run writes the new one, and nothing is rewritten in place.
#include <filesystem>
#include <string>

namespace fvg {

class OutputFolder {
 public:
  // Creates the temporary sibling "<parent>/.<name>.fvg-tmp-<pid>-<n>" of `final_dir` (and the
  // parent when missing). Temporary siblings of `final_dir` left by runs that were killed are
  // removed. `owner` names the app in the manifest ("fvg-render"). Throws fvg::Error naming
  // `final_dir` when it exists and is not a folder, or when the temporary cannot be made.
  OutputFolder(const std::filesystem::path& final_dir, std::string owner);
  // Uncommitted: removes the temporary folder; `final_dir` was never touched.
  ~OutputFolder();
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;

  // Where the run writes.
  const std::filesystem::path& path() const { return temp_; }
  // Where the outputs end up (absolute).
  const std::filesystem::path& final_path() const { return final_; }
  bool committed() const { return committed_; }

  // Moves the outputs into place (see above). Throws fvg::Error naming `final_dir` when the
  // existing folder holds what cannot be carried over (a mount point, more files than
  // limits::kCarriedFiles) or the exchange fails; `final_dir` is then as it was.
  void Commit();

  static constexpr const char* kManifestName = ".fvg-outputs.json";

 private:
  std::filesystem::path final_;
  std::filesystem::path temp_;
  std::string owner_;
  bool committed_ = false;
};

}  // namespace fvg
