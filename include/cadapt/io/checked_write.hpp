#pragma once
/// @file checked_write.hpp
/// Writes whose failure is never silent: a text file written whole or an error naming it, a
/// folder created or an error, log.csv whose failed write is reported after the run.

#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "cadapt/io/csv_log.hpp"

namespace cadapt {

/// The results could not be written where they belong (the command line's exit status 4): a
/// write failed (disk full, I/O error, file-size limit), or the output folder was taken by
/// another run meanwhile. what() names the file, the system's reason and where what was written
/// is kept.
struct OutputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Writes `text` to `path` (created or truncated), checking every write and the close; throws
/// OutputError "<path>: write failed: <reason>" (or "cannot create the file").
void write_text_file(const std::filesystem::path& path, const std::string& text);

/// Creates the folder `path` and its parents; throws OutputError naming it and the reason.
void create_folder(const std::filesystem::path& path);

/// log.csv of a run, as CsvLogWriter writes it, but a failed write is recorded instead of thrown
/// at end(): the run still returns its metrics, and check() reports the failure afterwards.
class CheckedLog final : public LogSink {
 public:
  /// Opens `path`; throws OutputError if it cannot.
  explicit CheckedLog(const std::filesystem::path& path);
  void begin(const std::vector<std::string>& columns) override { log_->begin(columns); }
  void row(const double* values, std::size_t count) override { log_->row(values, count); }
  void end() override;
  void flush() override { log_->flush(); }
  /// Throws OutputError if the log could not be written completely (call after end()).
  void check() const;

 private:
  std::optional<CsvLogWriter> log_;
  std::string error_;
};

}  // namespace cadapt
