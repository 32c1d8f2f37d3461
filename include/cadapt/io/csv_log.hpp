#pragma once
/// @file csv_log.hpp
/// The log as a CSV file: a LogSink that streams rows through a fixed buffer.

#include <cstdio>
#include <string>
#include <vector>

#include "cadapt/sim/log_sink.hpp"

namespace cadapt {

/// Streams rows to a CSV file through a fixed buffer (memory does not grow with the run). Numbers
/// are written with 10 significant digits, byte for byte as printf's "%.10g" (tests/
/// simulation_test.cpp checks it against fmt); `row` allocates nothing.
class CsvLogWriter final : public LogSink {
 public:
  /// Opens `path` for writing; throws std::runtime_error naming the path if it cannot.
  explicit CsvLogWriter(const std::string& path);
  ~CsvLogWriter() override;
  CsvLogWriter(const CsvLogWriter&) = delete;
  CsvLogWriter& operator=(const CsvLogWriter&) = delete;
  void begin(const std::vector<std::string>& columns) override;
  void row(const double* values, std::size_t count) override;
  /// Flushes and closes; throws std::runtime_error naming the path and the system's reason if
  /// any of the data could not be written (the file then ends where the failed write began).
  void end() override;
  /// Writes the buffered rows to the file and fflush-es it (a failure is reported by end()).
  void flush() override;

 private:
  void write(const char* data, std::size_t size);
  void write_buffer();
  std::string path_;
  std::FILE* file_ = nullptr;
  std::vector<char> buf_;
  std::size_t used_ = 0;
  bool failed_ = false;
  int errno_ = 0;  // of the first failure
};

}  // namespace cadapt
