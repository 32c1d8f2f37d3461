#pragma once
/// @file output_dir.hpp
/// Output folders that are never half-written and never overwrite a user's results: a run writes
/// into a hidden staging folder and moves it into place at the end; every write is checked
/// (checked_write.hpp).

#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>

#include "cadapt/io/checked_write.hpp"

namespace cadapt {

/// The output folder cannot be used (bad input, the command line's exit status 2): a file or a
/// dangling link where the folder should be, a non-empty folder without `force`, a folder another
/// run is writing, one that cannot be created (no permission, read-only file system, too long).
/// Decided before a run starts. what() names the folder and the reason.
struct OutputFolderError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

/// Receives what the library did without being asked (one line, no trailing newline), e.g. the
/// staging folders of killed runs it removed. The command line prints it on stderr.
using NoticeFn = std::function<void(const std::string& notice)>;

/// The staging folder's name that the process `pid` uses beside a new folder named `name` (its
/// last path component): ".cadapt-<16 hex digits of a hash of name>.tmp-<pid>"; for `name` empty,
/// that of a default folder in out/<scenario>/ (".cadapt-default.tmp-<pid>"); inside an existing
/// folder it is ".cadapt.tmp-<pid>". Short whatever `name` is, and unique per destination.
std::string staging_folder_name(const std::string& name, long pid);

/// A run's output folder. Everything about it is decided before the run starts: a folder that
/// cannot be created or written is bad input (OutputFolderError) then, not at the end.
class OutputDir {
 public:
  /// `out` empty: a new folder out/<scenario>/<date-time>/ (a `latest` link beside it), written
  /// beside and renamed into place. `out` given and missing: created the same way. `out` given
  /// and an existing folder (or a link to one): refused if it is not empty, unless `force`;
  /// filled in place at the end (a hidden staging folder inside it holds the run meanwhile).
  /// Staging folders of runs that were killed (their process gone) are removed first, and said
  /// to `notice` (if set). Throws OutputFolderError, or OutputError if the disk is full or failing.
  OutputDir(const std::string& out, const std::string& scenario, bool force,
            const NoticeFn& notice = {});
  /// Removes the staging folder if the run neither committed nor kept it.
  ~OutputDir();
  OutputDir(const OutputDir&) = delete;
  OutputDir& operator=(const OutputDir&) = delete;

  /// Where to write while the run goes on.
  const std::filesystem::path& staging() const { return staging_; }
  /// Where the results are once committed (as the user named it).
  const std::filesystem::path& final_path() const { return display_; }
  /// Moves the results into place. Never replaces results but under --force: a default folder
  /// taken meanwhile by a concurrent run moves on to the next free suffix (-2, -3, …); an --out
  /// folder taken meanwhile too, but then commit throws OutputError saying where they went.
  void commit();
  /// Gives up on committing and keeps what was written under a visible name beside (or, for an
  /// existing --out folder, inside) the destination; returns "what was written is kept in …".
  std::string keep();
  /// Runs `f()`; an OutputError from it keeps the staging folder (keep()) and says where.
  template <class F>
  auto writing(F&& f) -> decltype(f()) {
    try {
      return f();
    } catch (const OutputError& e) {
      throw OutputError(kept_message(e.what()));
    }
  }

 private:
  enum class Mode { kDefault, kNew, kInPlace };
  void open_default(const std::string& scenario, const NoticeFn& notice);
  void prepare_in_place(const std::string& option, const NoticeFn& notice);
  void prepare_new(const std::string& option, const NoticeFn& notice);
  void open_staging(const std::string& option);
  void commit_rename();
  void commit_in_place();
  std::string kept_message(const std::string& what);

  Mode mode_ = Mode::kDefault;
  std::filesystem::path final_, staging_, display_;
  std::string stamp_;  // default folders: the date-time name the suffixes extend
  int next_suffix_ = 2;
  int lock_fd_ = -1;  // flock on the staging folder: held while this run lives
  bool force_ = false;
  bool committed_ = false;
  bool kept_ = false;
};

}  // namespace cadapt
