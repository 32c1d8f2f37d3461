// The output folder's rules, without the command line: results appear only when committed,
// never replace a user's files but with force, survive a failed write under a visible name, and
// the debris of killed runs is removed (only it).

#include "cadapt/io/output_dir.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>

#include <algorithm>
#include <vector>

#include "io_support.hpp"

namespace cadapt {
namespace {

using test::contains;
using test::read_text;
using test::write_text;
namespace fs = std::filesystem;

class OutputDirTest : public test::TempDirTest {
 protected:
  std::vector<std::string> names(const fs::path& folder) const {
    return test::folder_names(folder);
  }
};

// The message of the OutputFolderError that `make` throws (empty if none).
template <class F>
std::string folder_error(F&& make) {
  try {
    make();
  } catch (const OutputFolderError& e) {
    return e.what();
  }
  return "";
}

TEST_F(OutputDirTest, ANewFolderAppearsOnlyAtCommit) {
  const fs::path out = dir_ / "run";
  OutputDir dir(out.string(), "paper", false);
  EXPECT_EQ(dir.staging().parent_path(), dir_);
  EXPECT_EQ(dir.staging().filename().string(), staging_folder_name("run", ::getpid()));
  EXPECT_TRUE(dir.staging().filename().string().starts_with(".cadapt-"));
  write_text(dir.staging() / "metrics.json", "{}");
  EXPECT_FALSE(fs::exists(out));
  dir.commit();
  EXPECT_EQ(dir.final_path(), out);
  EXPECT_EQ(read_text(out / "metrics.json"), "{}");
  EXPECT_EQ(names(dir_), std::vector<std::string>{"run"});  // no staging folder left
}

TEST_F(OutputDirTest, AnUncommittedRunLeavesNothing) {
  {
    OutputDir dir((dir_ / "run").string(), "paper", false);
    write_text(dir.staging() / "log.csv", "t\n");
  }
  EXPECT_TRUE(names(dir_).empty());
}

TEST_F(OutputDirTest, ANonEmptyFolderNeedsForceAndIsThenReplacedInPlace) {
  const fs::path out = dir_ / "results";
  fs::create_directory(out);
  write_text(out / "old.txt", "old");
  EXPECT_EQ(folder_error([&] { OutputDir((out / "").string(), "paper", false); }),
            "--out " + out.string() +
                ": folder exists and is not empty; choose another folder or pass --force to "
                "replace it");
  EXPECT_EQ(read_text(out / "old.txt"), "old");

  OutputDir dir(out.string(), "paper", true);
  EXPECT_EQ(dir.staging().parent_path(), out);  // filled in place: the folder keeps its identity
  write_text(dir.staging() / "metrics.json", "new");
  EXPECT_EQ(read_text(out / "old.txt"), "old");  // nothing replaced before the commit
  dir.commit();
  EXPECT_EQ(names(out), std::vector<std::string>{"metrics.json"});
}

TEST_F(OutputDirTest, WhatCannotBeAFolderIsRefusedUpFront) {
  write_text(dir_ / "file", "x");
  EXPECT_EQ(folder_error([&] { OutputDir((dir_ / "file").string(), "paper", false); }),
            "--out " + (dir_ / "file").string() + ": exists and is not a folder");
  fs::create_symlink(dir_ / "nowhere", dir_ / "link");
  EXPECT_EQ(folder_error([&] { OutputDir((dir_ / "link").string(), "paper", false); }),
            "--out " + (dir_ / "link").string() + ": is a symbolic link to a missing folder");
  EXPECT_EQ(folder_error([&] { OutputDir((dir_ / "file" / "sub").string(), "paper", false); }),
            "--out " + (dir_ / "file" / "sub").string() +
                ": cannot use it as the output folder: Not a directory");
  EXPECT_FALSE(fs::exists(dir_ / "nowhere"));
}

TEST_F(OutputDirTest, ForceNeverDeletesTheWorkingFolder) {
  write_text(dir_ / "precious.txt", "x");
  const test::ScopedCwd cwd(dir_);
  EXPECT_TRUE(contains(folder_error([&] { OutputDir(dir_.string(), "paper", true); }),
                       "--force would delete the working folder"));
  EXPECT_TRUE(fs::exists(dir_ / "precious.txt"));
}

// A failed write keeps what was written under a visible name, and says where.
TEST_F(OutputDirTest, AFailedWriteKeepsWhatWasWritten) {
  const fs::path out = dir_ / "run";
  OutputDir dir(out.string(), "paper", false);
  const fs::path staging = dir.staging();
  const fs::path kept = dir_ / ("run.incomplete-" + std::to_string(::getpid()));
  try {
    dir.writing([&] {
      write_text(staging / "config.yaml", "a: 1\n");
      throw OutputError((staging / "log.csv").string() + ": write failed: No space left on device");
    });
    FAIL() << "no OutputError";
  } catch (const OutputError& e) {
    EXPECT_EQ(std::string(e.what()), (kept / "log.csv").string() +
                                         ": write failed: No space left on device; what was "
                                         "written is kept in " +
                                         kept.string());
  }
  EXPECT_EQ(read_text(kept / "config.yaml"), "a: 1\n");
  EXPECT_FALSE(fs::exists(out));
}

// A new --out folder another run created meanwhile: this run's results go beside it, and the
// error says where.
TEST_F(OutputDirTest, AFolderTakenMeanwhileIsNeverReplaced) {
  const fs::path out = dir_ / "run";
  OutputDir dir(out.string(), "paper", false);
  write_text(dir.staging() / "metrics.json", "mine");
  fs::create_directory(out);
  write_text(out / "metrics.json", "theirs");
  try {
    dir.commit();
    FAIL() << "no OutputError";
  } catch (const OutputError& e) {
    EXPECT_EQ(std::string(e.what()), "--out " + out.string() +
                                         ": another run filled this folder while this one ran; "
                                         "these results are in " +
                                         out.string() + "-2");
  }
  EXPECT_EQ(read_text(out / "metrics.json"), "theirs");
  EXPECT_EQ(read_text(dir_ / "run-2" / "metrics.json"), "mine");
}

TEST_F(OutputDirTest, AFileWrittenIntoAnInPlaceFolderMeanwhileStopsTheCommit) {
  const fs::path out = dir_ / "results";
  fs::create_directory(out);
  OutputDir dir(out.string(), "paper", false);
  write_text(dir.staging() / "metrics.json", "mine");
  write_text(out / "notes.txt", "someone else's");
  EXPECT_THROW(dir.commit(), OutputError);
  EXPECT_EQ(read_text(out / "notes.txt"), "someone else's");
  EXPECT_EQ(read_text(out / ("incomplete-" + std::to_string(::getpid())) / "metrics.json"), "mine");
}

// Default folders: out/<scenario>/<date-time>[-N], the latest one linked as `latest`.
TEST_F(OutputDirTest, DefaultFoldersAreNewEachTimeAndLinkedAsLatest) {
  const test::ScopedCwd cwd(dir_);
  fs::path first, second;
  for (fs::path* p : {&first, &second}) {
    OutputDir dir("", "paper", false);
    write_text(dir.staging() / "metrics.json", "x");
    dir.commit();
    *p = dir.final_path();
  }
  EXPECT_NE(first, second);
  EXPECT_EQ(first.parent_path(), fs::path("out") / "paper");
  EXPECT_EQ(first.filename().string().size(), 15u) << first;  // YYYYmmdd-HHMMSS
  EXPECT_TRUE(fs::exists(dir_ / second / "metrics.json"));
  EXPECT_EQ(fs::read_symlink(dir_ / "out" / "paper" / "latest"), second.filename());
}

// The staging folders of killed runs go (and are told to the NoticeFn); a live run's folder
// and anything holding files cadapt does not write stay.
TEST_F(OutputDirTest, OnlyTheDebrisOfKilledRunsIsRemoved) {
  const fs::path debris = dir_ / staging_folder_name("run", test::dead_pid());
  const fs::path foreign = dir_ / staging_folder_name("run", test::dead_pid());
  fs::create_directory(debris);
  write_text(debris / "log.csv", "t\n");
  fs::create_directory(foreign);
  write_text(foreign / "thesis.tex", "mine");
  std::vector<std::string> notices;
  {
    OutputDir dir((dir_ / "run").string(), "paper", false,
                  [&](const std::string& n) { notices.push_back(n); });
  }
  EXPECT_FALSE(fs::exists(debris));
  EXPECT_TRUE(fs::exists(foreign / "thesis.tex"));
  ASSERT_EQ(notices.size(), 1u);
  EXPECT_EQ(notices[0],
            "removed 1 staging folder(s) of runs that were killed before they "
            "finished: " +
                debris.string());
}

TEST_F(OutputDirTest, ALiveRunsStagingFolderRefusesASecondRun) {
  const long live = ::getppid();
  const fs::path staging = dir_ / staging_folder_name("run", live);
  fs::create_directory(staging);
  const int fd = ::open(staging.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);  // as the live run holds it
  EXPECT_EQ(folder_error([&] { OutputDir((dir_ / "run").string(), "paper", false); }),
            "--out " + (dir_ / "run").string() + ": another cadapt run (pid " +
                std::to_string(live) + ") is writing this folder");
  ::close(fd);
  EXPECT_TRUE(fs::exists(staging));
}

// A name near NAME_MAX (255 bytes) stages under a short name, and a failed write keeps its files
// under a visible name cut to fit; names sharing all but their last byte never collide.
TEST_F(OutputDirTest, LongNamesStageAndKeepUnderNamesThatFit) {
  const std::string a(250, 'a'), b = std::string(249, 'a') + "b";
  OutputDir da((dir_ / a).string(), "paper", false);
  OutputDir db((dir_ / b).string(), "paper", false);
  EXPECT_NE(da.staging(), db.staging());
  EXPECT_LT(da.staging().filename().string().size(), 48u) << da.staging();
  const std::string pid = std::to_string(::getpid());
  auto fail = [](OutputDir& d) {
    try {
      d.writing([&] {
        write_text(d.staging() / "config.yaml", "a: 1\n");
        throw OutputError("log.csv: write failed: File too large");
      });
    } catch (const OutputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string suffix = ".incomplete-" + pid;
  const fs::path kept_a = dir_ / (std::string(255 - suffix.size(), 'a') + suffix);
  EXPECT_TRUE(contains(fail(da), "what was written is kept in " + kept_a.string()));
  EXPECT_EQ(read_text(kept_a / "config.yaml"), "a: 1\n");
  // b cut to fit is a cut to fit too: the next free suffix.
  const fs::path kept_b = dir_ / (std::string(255 - suffix.size() - 2, 'a') + suffix + "-2");
  EXPECT_TRUE(contains(fail(db), "what was written is kept in " + kept_b.string()));
  EXPECT_EQ(read_text(kept_b / "config.yaml"), "a: 1\n");
  for (const auto& n : names(dir_)) EXPECT_NE(n[0], '.') << "a hidden folder left: " << n;
}

// identify and excite stage their files like simulate: a killed run's are removed too.
TEST_F(OutputDirTest, TheDebrisOfKilledIdentifyAndExciteRunsIsRemoved) {
  const test::ScopedCwd cwd(dir_);
  const std::vector<std::pair<std::string, std::vector<const char*>>> commands{
      {"identify",
       {"identified.json", "identified.yaml", "report.md", "fit.csv", "estimates.csv",
        "validation.csv", "figures"}},
      {"excite", {"excitation.yaml", "excitation.json", "report.md", "motion.csv", "figures"}}};
  for (const auto& [command, files] : commands) {
    const fs::path debris = fs::path("out") / command / staging_folder_name("", test::dead_pid());
    fs::create_directories(debris / "figures");
    for (const char* f : files) {
      if (std::string(f) != "figures") write_text(debris / f, "x");
    }
    std::vector<std::string> notices;
    OutputDir dir("", command, false, [&](const std::string& n) { notices.push_back(n); });
    EXPECT_FALSE(fs::exists(debris)) << command;
    ASSERT_EQ(notices.size(), 1u) << command;
    EXPECT_TRUE(contains(notices[0], debris.string())) << notices[0];
  }
}

}  // namespace
}  // namespace cadapt
