#include "cadapt/io/output_dir.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <climits>  // NAME_MAX
#include <csignal>  // kill(pid, 0): is a staging folder's process alive
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <optional>
#include <set>
#include <vector>

namespace fs = std::filesystem;

namespace cadapt {
namespace {
std::string timestamp() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  localtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y%m%d-%H%M%S", &tm);
  return buf;
}

std::string errno_text(int e) { return std::strerror(e); }

// A folder that cannot be created is bad input (exit status 2: a path without permission, on a
// read-only file system, too long, through a file) unless the disk is full or failing (the
// class of a failed write, exit status 4).
[[noreturn]] void cannot_create(const std::string& option, const fs::path& p, int e) {
  const std::string msg =
      fmt::format("{}: cannot create the output folder {}: {}", option, p.string(), errno_text(e));
  if (e == ENOSPC || e == EDQUOT || e == EIO || e == EFBIG) throw OutputError(msg);
  throw OutputFolderError(msg);
}

void make_folders(const fs::path& p, const std::string& option) {
  std::error_code ec;
  fs::create_directories(p, ec);
  if (ec) cannot_create(option, p, ec.value());
}

// --- staging folders ---------------------------------------------------------------------------
// A staging folder is ".cadapt-<hash>.tmp-<pid>" beside a new destination (the hash of the
// destination's name: the next run into the same place finds it), ".cadapt-default.tmp-<pid>"
// in out/<scenario>/, ".cadapt.tmp-<pid>" inside an existing --out folder. Each is short
// whatever the destination's name (never near NAME_MAX) and differs for every destination and
// process: no truncated copy of the name, which two destinations could share. The run holds an
// flock on it while it lives, so that a later run can tell the debris of a killed run (no such
// process, lock free) from a live run's folder.

// Not file names, so never a destination's: the kinds of staging folder whose name is fixed.
const char* const kInPlaceName = "/";  // inside an existing --out folder
const char* const kDefaultName = "";   // every default folder of out/<scenario>/

// FNV-1a, 64 bits: the same on every build and machine (a staging folder outlives its process).
std::string name_hash(const std::string& name) {
  std::uint64_t h = 14695981039346656037ULL;
  for (const unsigned char c : name) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  return fmt::format("{:016x}", h);
}

// The staging name's part before the pid.
std::string staging_prefix(const std::string& name) {
  if (name == kInPlaceName) return ".cadapt.tmp-";
  return fmt::format(".cadapt-{}.tmp-", name == kDefaultName ? "default" : name_hash(name));
}

std::string staging_name(const std::string& name, long pid) {
  return fmt::format("{}{}", staging_prefix(name), pid);
}

// The pid of a staging folder named for `name` (nullopt if `entry` is not one).
std::optional<long> staging_pid(const std::string& entry, const std::string& name) {
  const std::string prefix = staging_prefix(name);
  if (entry.size() <= prefix.size() || entry.compare(0, prefix.size(), prefix) != 0) return {};
  const std::string digits = entry.substr(prefix.size());
  if (digits.size() > 9 || digits.find_first_not_of("0123456789") != std::string::npos) return {};
  const long pid = std::stol(digits);
  if (pid <= 0) return {};
  return pid;
}

// `name` + `suffix` as one file name of at most NAME_MAX bytes: `name` cut (at the start of a
// UTF-8 character) where it is too long. The suffix carries the pid.
std::string fitting_name(const std::string& name, const std::string& suffix) {
  if (name.size() + suffix.size() <= NAME_MAX) return name + suffix;
  std::size_t keep = NAME_MAX - suffix.size();
  while (keep > 0 && (static_cast<unsigned char>(name[keep]) & 0xC0) == 0x80) --keep;
  return name.substr(0, keep) + suffix;
}

bool process_alive(long pid) { return ::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM; }

// True if no process holds the folder's lock (its run has ended, however), false if one does;
// nullopt if the folder cannot be opened to tell.
std::optional<bool> lock_is_free(const fs::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC | O_NOFOLLOW);
  if (fd < 0) return std::nullopt;
  const bool free = ::flock(fd, LOCK_EX | LOCK_NB) == 0;
  ::close(fd);
  return free;
}

// Only what cadapt writes into a staging folder (anything else: not ours, never removed): the
// files of simulate and run, compare, identify and excite.
bool holds_only_results(const fs::path& dir) {
  static const std::set<std::string> ours{
      "config.yaml",     "log.csv",    "metrics.json",  "timing.json",     "figures",
      "summary.csv",     "summary.md", "runs",          "identified.json", "identified.yaml",
      "report.md",       "fit.csv",    "estimates.csv", "validation.csv",  "excitation.yaml",
      "excitation.json", "motion.csv"};
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    if (!ours.count(it->path().filename().string())) return false;
  }
  return !ec;
}

struct StagingScan {
  std::vector<std::string> removed;  // debris of ended runs, removed
  long live_pid = 0;                 // a live run's staging folder for the same destination
};

// Removes, in `folder`, the staging folders for `name` (kDefaultName: default folders) of runs that
// ended without finishing: exact name pattern, a real folder, lock free, no such process, and
// holding only files cadapt writes. Reports a locked one (a live run's) instead.
StagingScan clean_stale_staging(const fs::path& folder, const std::string& name,
                                const NoticeFn& notice) {
  StagingScan scan;
  std::error_code ec;
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string entry = it->path().filename().string();
    const auto pid = staging_pid(entry, name);
    if (!pid || *pid == ::getpid()) continue;
    std::error_code sec;
    if (!fs::is_directory(fs::symlink_status(it->path(), sec))) continue;
    const std::optional<bool> free = lock_is_free(it->path());
    if (!free) continue;  // not ours to judge
    if (!*free) {
      scan.live_pid = *pid;  // a running cadapt holds it
      continue;
    }
    // Not locked: a killed run's, unless its pid lives (a run between mkdir and flock, an
    // unrelated process that reuses the pid): then it is left alone.
    if (process_alive(*pid) || !holds_only_results(it->path())) continue;
    std::error_code rec;
    fs::remove_all(it->path(), rec);
    if (!rec) scan.removed.push_back((folder / entry).string());
  }
  if (!scan.removed.empty() && notice) {
    std::string list;
    for (const auto& r : scan.removed) list += (list.empty() ? "" : ", ") + r;
    notice(
        fmt::format("removed {} staging folder(s) of runs that were killed before they "
                    "finished: {}",
                    scan.removed.size(), list));
  }
  return scan;
}

// lstat/stat without exceptions: 0, or errno.
int stat_errno(const fs::path& p, struct stat& st, bool follow) {
  const int r = follow ? ::stat(p.c_str(), &st) : ::lstat(p.c_str(), &st);
  return r == 0 ? 0 : errno;
}

// `path` is `ancestor` or inside it (both absolute and canonical).
bool is_within(const fs::path& path, const fs::path& ancestor) {
  auto a = ancestor.begin();
  for (auto p = path.begin(); a != ancestor.end(); ++a, ++p) {
    if (p == path.end() || *p != *a) return false;
  }
  return true;
}

// --force deletes what the folder held: never the root, the working folder or the home folder
// (or a folder holding them).
void check_force_target(const fs::path& dir, const std::string& option) {
  std::error_code ec;
  const fs::path target = fs::canonical(dir, ec);
  if (ec) return;
  std::vector<std::pair<fs::path, const char*>> precious{{fs::current_path(ec), "working folder"}};
  if (const char* home = std::getenv("HOME")) precious.emplace_back(home, "home folder");
  for (const auto& [p, what] : precious) {
    std::error_code pec;
    const fs::path c = fs::canonical(p, pec);
    if (!pec && is_within(c, target)) {
      throw OutputFolderError(
          fmt::format("{}: --force would delete the {} ({}){}; choose "
                      "another folder",
                      option, what, c.string(), c == target ? "" : ", which is inside it"));
    }
  }
}

// Renames without replacing an existing entry (0, or errno).
int rename_no_replace(const fs::path& from, const fs::path& to) {
  if (::renameat2(AT_FDCWD, from.c_str(), AT_FDCWD, to.c_str(), RENAME_NOREPLACE) == 0) return 0;
  if (errno != EINVAL && errno != ENOSYS) return errno;
  // A file system without RENAME_NOREPLACE: check, then rename (a narrow race).
  struct stat st {};
  if (::lstat(to.c_str(), &st) == 0) return EEXIST;
  return ::rename(from.c_str(), to.c_str()) == 0 ? 0 : errno;
}

std::vector<std::string> entries(const fs::path& dir) {
  std::vector<std::string> out;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    out.push_back(it->path().filename().string());
  }
  if (ec) {
    throw OutputError(fmt::format("{}: cannot list the folder: {}", dir.string(), ec.message()));
  }
  return out;
}

}  // namespace

std::string staging_folder_name(const std::string& name, long pid) {
  return staging_name(name, pid);
}

// --- the output folder ---------------------------------------------------------------------------

OutputDir::OutputDir(const std::string& out, const std::string& scenario, bool force,
                     const NoticeFn& notice) {
  force_ = force;
  if (out.empty()) {
    open_default(scenario, notice);
    return;
  }
  // The folder as the user named it, without trailing slashes.
  std::string shown = out;
  while (shown.size() > 1 && shown.back() == '/') shown.pop_back();
  display_ = shown;
  const std::string option = "--out " + shown;
  struct stat st {};
  const int lerr = stat_errno(display_, st, false);
  const int err = lerr ? lerr : stat_errno(display_, st, true);
  if (lerr == 0 && err == ENOENT) {
    throw OutputFolderError(fmt::format("{}: is a symbolic link to a missing folder", option));
  }
  if (err == 0 && !S_ISDIR(st.st_mode)) {
    throw OutputFolderError(fmt::format("{}: exists and is not a folder", option));
  }
  if (err != 0 && err != ENOENT) {
    throw OutputFolderError(
        fmt::format("{}: cannot use it as the output folder: {}", option, errno_text(err)));
  }
  if (err == 0) {
    prepare_in_place(option, notice);
  } else {
    prepare_new(option, notice);
  }
  open_staging(option);
}

// A new folder per run: running the main job twice never fails and never overwrites.
void OutputDir::open_default(const std::string& scenario, const NoticeFn& notice) {
  const fs::path base = fs::path("out") / (scenario.empty() ? "run" : scenario);
  make_folders(base, "default output folder (choose one with --out)");
  clean_stale_staging(base, kDefaultName, notice);
  stamp_ = timestamp();
  final_ = base / stamp_;
  std::error_code ec;
  while (fs::exists(final_, ec) || ec) {
    if (ec) cannot_create("default output folder", final_, ec.value());
    final_ = base / fmt::format("{}-{}", stamp_, next_suffix_++);
  }
  display_ = final_;
  staging_ = base / staging_name(kDefaultName, ::getpid());
  open_staging("default output folder (choose one with --out)");
}

// An existing folder (or a link to one) is filled in place: it keeps its identity (links to
// it, permissions, a shell sitting in it).
void OutputDir::prepare_in_place(const std::string& option, const NoticeFn& notice) {
  mode_ = Mode::kInPlace;
  final_ = display_;
  const StagingScan scan = clean_stale_staging(final_, kInPlaceName, notice);
  if (scan.live_pid) {
    throw OutputFolderError(fmt::format(
        "{}: another cadapt run (pid {}) is writing into this folder", option, scan.live_pid));
  }
  std::error_code ec;
  const bool empty = fs::is_empty(final_, ec);
  if (ec) {
    throw OutputFolderError(fmt::format("{}: cannot read the folder: {}", option, ec.message()));
  }
  if (!empty && !force_) {
    throw OutputFolderError(
        fmt::format("{}: folder exists and is not empty; choose another "
                    "folder or pass --force to replace it",
                    option));
  }
  if (!empty) check_force_target(final_, option);
  staging_ = final_ / staging_name(kInPlaceName, ::getpid());
}

// A new folder: created beside, renamed into place.
void OutputDir::prepare_new(const std::string& option, const NoticeFn& notice) {
  mode_ = Mode::kNew;
  std::error_code ec;
  final_ = fs::weakly_canonical(fs::absolute(display_, ec), ec);
  if (ec || final_.filename().empty()) {
    throw OutputFolderError(fmt::format("{}: cannot use it as the output folder: {}", option,
                                        ec ? ec.message() : "no folder name"));
  }
  make_folders(final_.parent_path(), option);
  const std::string name = final_.filename().string();
  const StagingScan scan = clean_stale_staging(final_.parent_path(), name, notice);
  if (scan.live_pid) {
    throw OutputFolderError(fmt::format("{}: another cadapt run (pid {}) is writing this folder",
                                        option, scan.live_pid));
  }
  staging_ = final_.parent_path() / staging_name(name, ::getpid());
}

// Creates the staging folder and takes its lock; a failure is bad input (exit status 2).
void OutputDir::open_staging(const std::string& option) {
  std::error_code ec;
  fs::remove_all(staging_, ec);  // our own pid's: a leftover of a previous process with it
  if (::mkdir(staging_.c_str(), 0777) != 0) cannot_create(option, staging_, errno);
  lock_fd_ = ::open(staging_.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (lock_fd_ >= 0) ::flock(lock_fd_, LOCK_EX | LOCK_NB);
}

OutputDir::~OutputDir() {
  if (!committed_ && !kept_) {
    std::error_code ec;
    fs::remove_all(staging_, ec);
  }
  if (lock_fd_ >= 0) ::close(lock_fd_);
}

std::string OutputDir::keep() {
  if (committed_) return "the results are in " + display_.string();
  if (kept_) return "what was written is kept in " + staging_.string();
  kept_ = true;
  // A visible name that fits NAME_MAX whatever the destination's; -2, -3, … if it is taken (a
  // destination's name cut to fit can be another's).
  const fs::path parent = mode_ == Mode::kInPlace ? final_ : final_.parent_path();
  const bool inside = mode_ == Mode::kInPlace;
  const std::string name = inside ? "" : final_.filename().string();
  for (int n = 1; n <= 100; ++n) {
    const std::string suffix = fmt::format("{}incomplete-{}{}", inside ? "" : ".", ::getpid(),
                                           n == 1 ? "" : fmt::format("-{}", n));
    const fs::path kept = parent / fitting_name(name, suffix);
    const int err = rename_no_replace(staging_, kept);
    if (err == 0) {
      staging_ = kept;
      return "what was written is kept in " + kept.string();
    }
    if (err != EEXIST && err != ENOTEMPTY) break;
  }
  return fmt::format(
      "what was written is kept in {} (move it away: a later run there removes "
      "it)",
      staging_.string());
}

// `what` (naming files in the staging folder) with the files where they are kept, and where.
std::string OutputDir::kept_message(const std::string& what) {
  const std::string before = staging_.string();
  const std::string where = keep();
  std::string msg = what;
  const std::string after = staging_.string();
  for (std::size_t at = 0; (at = msg.find(before, at)) != std::string::npos; at += after.size()) {
    msg.replace(at, before.size(), after);
  }
  return msg + "; " + where;
}

void OutputDir::commit() {
  if (mode_ == Mode::kInPlace) {
    commit_in_place();
  } else {
    commit_rename();
  }
}

void OutputDir::commit_rename() {
  // rename(2) moves a folder onto a missing or an empty folder only, atomically: whatever another
  // run put at final_ in the meantime is never replaced.
  const fs::path wanted = final_;
  const std::string base_name = mode_ == Mode::kDefault ? stamp_ : wanted.filename().string();
  for (;;) {
    if (::rename(staging_.c_str(), final_.c_str()) == 0) break;
    const int e = errno;
    if (e != ENOTEMPTY && e != EEXIST) {
      throw OutputError(fmt::format("{}: cannot move the results into place: {}; {}",
                                    final_.string(), errno_text(e), keep()));
    }
    final_ = wanted.parent_path() / fmt::format("{}-{}", base_name, next_suffix_++);
  }
  committed_ = true;
  if (mode_ == Mode::kDefault) {
    display_ = final_;
    const fs::path link = final_.parent_path() / "latest";
    std::error_code ec;
    fs::remove(link, ec);
    fs::create_directory_symlink(final_.filename(), link, ec);  // best effort
  } else if (final_ != wanted) {
    const fs::path shown = display_;
    display_ = display_.parent_path() / final_.filename();
    throw OutputError(
        fmt::format("--out {}: another run filled this folder while this one ran; "
                    "these results are in {}",
                    shown.string(), display_.string()));
  }
}

void OutputDir::commit_in_place() {
  const std::string own = staging_.filename().string();
  std::vector<std::string> old;
  for (const auto& e : entries(final_)) {
    if (e != own) old.push_back(e);
  }
  fs::path aside;
  if (!old.empty()) {
    if (!force_) {
      throw OutputError(
          fmt::format("--out {}: another program wrote into this folder while this "
                      "run ran; {}",
                      display_.string(), keep()));
    }
    // --force: the old contents move aside first, so that a failure leaves either the old or
    // the new results (both inside the folder), never neither.
    aside = final_ / fmt::format(".cadapt-old.tmp-{}", ::getpid());
    if (::mkdir(aside.c_str(), 0700) != 0) {
      throw OutputError(fmt::format("{}: cannot replace the old results: {}; {}", display_.string(),
                                    errno_text(errno), keep()));
    }
    for (const auto& e : old) {
      if (::rename((final_ / e).c_str(), (aside / e).c_str()) != 0) {
        throw OutputError(
            fmt::format("{}: cannot move the old {} aside: {} (the old results "
                        "are in {}); {}",
                        display_.string(), e, errno_text(errno), aside.string(), keep()));
      }
    }
  }
  for (const auto& e : entries(staging_)) {
    if (const int err = rename_no_replace(staging_ / e, final_ / e)) {
      throw OutputError(fmt::format("{}: cannot move {} into place: {}; {}", display_.string(), e,
                                    errno_text(err), keep()));
    }
  }
  committed_ = true;
  std::error_code ec;
  fs::remove(staging_, ec);
  if (!aside.empty()) fs::remove_all(aside, ec);
}

}  // namespace cadapt
