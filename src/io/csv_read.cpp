#include "cadapt/io/csv_read.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <set>
#include <string_view>

#include "cadapt/io/input_file.hpp"

namespace cadapt {
namespace {

// The lines of the file, opened as every input file is (input_file.hpp: a regular file within
// the bound, never blocking on a FIFO). A line ends at LF, CRLF or a lone CR (spreadsheets on
// some systems still write CR alone); a UTF-8 byte-order mark before the header is dropped.
class LineReader {
 public:
  LineReader(const std::filesystem::path& path, std::uintmax_t max_bytes)
      : file_(open(path, max_bytes)) {}

  // The next line without its line end; false at the end of the file.
  bool next_line(std::string& line, std::size_t max_line) {
    line.clear();
    bool ended = false;
    while (!ended) {
      if (pos_ == end_ && !refill()) {
        if (line.empty() && !partial_) return false;
        break;
      }
      if (after_cr_) {  // the LF of a CRLF split across two reads
        after_cr_ = false;
        if (buf_[pos_] == '\n') ++pos_;
        continue;
      }
      const char* begin = buf_.data() + pos_;
      const char* stop = begin;
      const char* last = buf_.data() + end_;
      while (stop != last && *stop != '\n' && *stop != '\r') ++stop;
      const auto take = static_cast<std::size_t>(stop - begin);
      if (line.size() + take > max_line) {
        fail(fmt::format("line {}: longer than {} bytes", line_ + 1, max_line));
      }
      line.append(begin, take);
      partial_ = true;
      pos_ += take;
      if (stop != last) {
        ended = true;
        ++pos_;
        if (*stop == '\r') {
          if (pos_ < end_) {
            if (buf_[pos_] == '\n') ++pos_;
          } else {
            after_cr_ = true;
          }
        }
      }
    }
    partial_ = false;
    ++line_;
    if (line_ == 1) drop_byte_order_mark(line);
    return true;
  }
  std::size_t line_number() const { return line_; }
  [[noreturn]] void fail(const std::string& what) const {
    throw CsvError(fmt::format("{}: {}", file_.shown_name(), what));
  }

 private:
  static InputFile open(const std::filesystem::path& path, std::uintmax_t max_bytes) {
    try {
      return InputFile(path, "CSV file", max_bytes);
    } catch (const InputFileError& e) {
      throw CsvError(e.what());
    }
  }
  void drop_byte_order_mark(std::string& line) const {
    if (line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);
    if (line.rfind("\xFF\xFE", 0) == 0 || line.rfind("\xFE\xFF", 0) == 0) {
      fail("UTF-16 text (a byte-order mark FF FE or FE FF); a CSV file is read as UTF-8");
    }
  }
  bool refill() {
    if (buf_.empty()) buf_.resize(std::size_t{1} << 20);
    std::size_t r = 0;
    try {
      r = file_.read_some(buf_.data(), buf_.size());
    } catch (const InputFileError& e) {
      throw CsvError(e.what());
    }
    pos_ = 0;
    end_ = r;
    return r > 0;
  }
  InputFile file_;
  std::vector<char> buf_;
  std::size_t pos_ = 0, end_ = 0, line_ = 0;
  bool after_cr_ = false;  // the last line ended at a CR that was the last byte read
  bool partial_ = false;   // some of the current line has been read
};

// Splits at commas (no quoting: a numeric table has none).
void split(std::string_view line, std::vector<std::string_view>& fields) {
  fields.clear();
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    fields.push_back(line.substr(
        start, comma == std::string_view::npos ? std::string_view::npos : comma - start));
    if (comma == std::string_view::npos) return;
    start = comma + 1;
  }
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

// A field as a number: from_chars reads decimal and scientific notation, nan and inf.
bool parse_number(std::string_view s, double& x) {
  s = trim(s);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return false;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), x);
  return ec == std::errc() && ptr == s.data() + s.size();
}

std::string shown(std::string_view s) {
  std::string t(s.substr(0, 40));
  for (char& c : t) {
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = '?';
  }
  return s.size() > 40 ? t + "..." : t;
}

std::vector<std::string> read_header(LineReader& in, const CsvLimits& limits) {
  std::string line;
  while (in.next_line(line, limits.max_line)) {
    if (!trim(line).empty()) break;
  }
  if (trim(line).empty()) in.fail("empty: a header line of column names is expected");
  std::vector<std::string_view> fields;
  split(line, fields);
  if (fields.size() > limits.max_columns) {
    in.fail(fmt::format("line {}: {} columns; at most {} are read", in.line_number(), fields.size(),
                        limits.max_columns));
  }
  std::vector<std::string> header;
  std::set<std::string> seen;
  for (std::size_t j = 0; j < fields.size(); ++j) {
    const std::string name(trim(fields[j]));
    if (name.empty()) {
      in.fail(fmt::format("line {}: column {} of the header has no name", in.line_number(), j + 1));
    }
    if (!seen.insert(name).second) {
      in.fail(fmt::format("line {}: the column name '{}' appears twice in the header",
                          in.line_number(), shown(name)));
    }
    header.push_back(name);
  }
  return header;
}

}  // namespace

long CsvColumns::find(const std::string& name) const {
  for (std::size_t j = 0; j < kept.size(); ++j) {
    if (header[kept[j]] == name) return static_cast<long>(j);
  }
  return -1;
}

CsvColumns read_csv(const std::filesystem::path& path,
                    const std::function<bool(const std::string& name)>& keep,
                    const CsvLimits& limits) {
  LineReader in(path, limits.max_bytes);
  CsvColumns out;
  out.header = read_header(in, limits);
  for (std::size_t j = 0; j < out.header.size(); ++j) {
    if (keep(out.header[j])) out.kept.push_back(j);
  }
  out.data.resize(out.kept.size());
  std::string line;
  std::vector<std::string_view> fields;
  while (in.next_line(line, limits.max_line)) {
    if (trim(line).empty()) continue;
    split(line, fields);
    if (fields.size() != out.header.size()) {
      in.fail(fmt::format("line {}: {} fields; the header has {} columns", in.line_number(),
                          fields.size(), out.header.size()));
    }
    if ((out.rows + 1) * out.kept.size() > limits.max_values) {
      in.fail(fmt::format("line {}: more than {} values in the columns read", in.line_number(),
                          limits.max_values));
    }
    for (std::size_t j = 0; j < out.kept.size(); ++j) {
      double x = 0.0;
      const std::string_view field = fields[out.kept[j]];
      if (!parse_number(field, x)) {
        in.fail(fmt::format("line {}, column '{}': '{}' is not a number", in.line_number(),
                            out.header[out.kept[j]], shown(field)));
      }
      out.data[j].push_back(x);
    }
    ++out.rows;
  }
  return out;
}

}  // namespace cadapt
