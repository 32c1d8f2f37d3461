#pragma once
/// @file csv_read.hpp
/// Reading a numeric CSV file with a header line (a `log.csv` of `cadapt simulate` or `cadapt
/// run`, or any such table), bounded in every dimension before anything is allocated for it.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace cadapt {

/// A CSV file that cannot be read as a numeric table (bad input: the command line's exit status
/// 2). what() names the file (and the line and column where it applies), what was found and
/// what was expected.
struct CsvError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

/// What read_csv accepts at most.
struct CsvLimits {
  std::uintmax_t max_bytes = std::uintmax_t{2} << 30;  ///< File size (2 GiB) [bytes].
  std::size_t max_line = std::size_t{1} << 20;         ///< One line (1 MiB) [bytes].
  std::size_t max_columns = 4096;                      ///< Columns of the header.
  std::size_t max_values = std::size_t{128} << 20;     ///< Values kept, rows × kept columns.
};

/// The kept columns of a CSV file.
struct CsvColumns {
  std::vector<std::string> header;        ///< Every column name, in file order.
  std::vector<std::size_t> kept;          ///< Indices into `header` of the kept columns.
  std::vector<std::vector<double>> data;  ///< data[j][r]: kept column j, row r.
  std::size_t rows = 0;                   ///< Data rows (the header excluded).
  /// Index into `data` of the kept column `name`, or −1 if it was not kept (or is absent).
  long find(const std::string& name) const;
};

/// Reads the header of `path` and the values of the columns whose name satisfies `keep` in every
/// row. The file must be a regular file within `limits` (opened as cadapt/io/input_file.hpp
/// opens every input file: a FIFO or a device is refused without blocking on it); the header a
/// comma-separated list of distinct non-empty names; every row as many fields as the header,
/// each kept field a number (decimal or scientific notation; `nan`, `inf` and `-inf` are numbers
/// here, the caller decides what they mean). Lines end at LF, CRLF or a lone CR; a UTF-8
/// byte-order mark before the header is dropped (UTF-16 text is refused); empty lines and a
/// final line without a line end are fine. Throws CsvError otherwise.
CsvColumns read_csv(const std::filesystem::path& path,
                    const std::function<bool(const std::string& name)>& keep,
                    const CsvLimits& limits = {});

}  // namespace cadapt
