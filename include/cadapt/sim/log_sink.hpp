#pragma once
/// @file log_sink.hpp
/// Where the closed loop's log rows go: the `LogSink` interface (io/csv_log.hpp streams them to
/// a file) and an in-memory sink for tests and tools.

#include <cstddef>
#include <string>
#include <vector>

namespace cadapt {

/// Receives one row per logged control period. Columns are fixed by `begin`.
class LogSink {
 public:
  virtual ~LogSink() = default;
  /// Called once before the first row with the column names.
  virtual void begin(const std::vector<std::string>& columns) = 0;
  /// One row of `columns.size()` values.
  virtual void row(const double* values, std::size_t count) = 0;
  /// Called once after the last row.
  virtual void end() {}
  /// Hands the rows so far to the operating system, so that they survive the process being
  /// killed (a hardware run's writer thread calls it every 100 ms, never the control loop).
  virtual void flush() {}
};

/// Keeps every row in memory (tests, small runs).
class MemoryLog final : public LogSink {
 public:
  void begin(const std::vector<std::string>& columns) override { columns_ = columns; }
  void row(const double* values, std::size_t count) override {
    rows_.emplace_back(values, values + count);
  }
  /// Column names.
  const std::vector<std::string>& columns() const { return columns_; }
  /// Logged rows.
  const std::vector<std::vector<double>>& rows() const { return rows_; }
  /// Index of a column by name; throws std::out_of_range if absent.
  std::size_t column(const std::string& name) const;
  /// One column as a vector.
  std::vector<double> series(const std::string& name) const;

 private:
  std::vector<std::string> columns_;
  std::vector<std::vector<double>> rows_;
};

}  // namespace cadapt
