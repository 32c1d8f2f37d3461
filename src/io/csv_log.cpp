#include "cadapt/io/csv_log.hpp"

#include <fmt/format.h>

#include <array>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <stdexcept>

namespace cadapt {

CsvLogWriter::CsvLogWriter(const std::string& path) : path_(path), buf_(1 << 20) {
  file_ = std::fopen(path.c_str(), "wb");
  if (!file_) {
    throw std::runtime_error(
        fmt::format("{}: cannot open for writing: {}", path, std::strerror(errno)));
  }
}

CsvLogWriter::~CsvLogWriter() {
  if (file_) std::fclose(file_);
}

void CsvLogWriter::write(const char* data, std::size_t size) {
  // After the first failure nothing more is written (the file ends at the last good block).
  if (failed_ || size == 0) return;
  if (std::fwrite(data, 1, size, file_) != size) {
    failed_ = true;
    errno_ = errno;
  }
}

void CsvLogWriter::write_buffer() {
  write(buf_.data(), used_);
  used_ = 0;
}

void CsvLogWriter::flush() {
  if (!file_) return;  // after end()
  write_buffer();
  if (!failed_ && std::fflush(file_) != 0) {
    failed_ = true;
    errno_ = errno;
  }
}

void CsvLogWriter::begin(const std::vector<std::string>& columns) {
  std::string header;
  for (std::size_t i = 0; i < columns.size(); ++i) header += (i ? "," : "") + columns[i];
  header += '\n';
  write(header.data(), header.size());
}

namespace {

// Exact powers of ten 10⁰ … 10²² (every one is a double without rounding).
constexpr double kPow10[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
                             1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};

// "00" "01" … "99": two digits at a time.
constexpr auto kDigitPairs = [] {
  std::array<char, 200> t{};
  for (int i = 0; i < 100; ++i) {
    t[2 * i] = static_cast<char>('0' + i / 10);
    t[2 * i + 1] = static_cast<char>('0' + i % 10);
  }
  return t;
}();

// Two digits at the front of d.
inline void put2(char* d, std::uint32_t x) { std::memcpy(d, &kDigitPairs[2 * x], 2); }
// Five digits (x < 10⁵) at the front of d.
inline void put5(char* d, std::uint32_t x) {
  const std::uint32_t hi = x / 10000, r = x % 10000;
  d[0] = static_cast<char>('0' + hi);
  put2(d + 1, r / 100);
  put2(d + 3, r % 100);
}

// Writes v as fmt's "{:.10g}" (= printf's %.10g) would, byte for byte, and returns the end; may
// scribble up to 24 bytes past the start (the caller's buffer has room). The common case — a
// finite value of magnitude 10⁻¹³ … 10³¹ whose 11th digit is not a near-tie — is done here: one
// correctly rounded scaling by an exact power of ten gives the ten leading digits (error
// < 2·10⁻⁶ of the last one, so rounding to nearest is decided right whenever the remainder is
// farther than 10⁻⁵ from ½); everything else is handed to fmt. ~13 ns instead of fmt's ~75 ns.
char* write_g10(char* p, double v) {
  const double a = std::abs(v);
  if (!(a >= 1e-13 && a < 1e31)) {
    if (a == 0.0) {
      if (std::signbit(v)) *p++ = '-';
      *p++ = '0';
      return p;
    }
    return fmt::format_to(p, "{:.10g}", v);  // tiny, huge, NaN, ±inf
  }
  // Decimal exponent X with 10^X <= a < 10^(X+1): estimated from the binary exponent e2
  // (a in [2^e2, 2^(e2+1)), floor(e2 log10 2) ≈ (e2 · 78913) >> 18), then corrected.
  const int e2 = static_cast<int>(std::bit_cast<std::uint64_t>(a) >> 52) - 1023;
  int X = (e2 * 78913) >> 18;
  double m = 0.0;
  for (int tries = 0; tries < 3; ++tries) {
    const int k = 9 - X;  // m = a · 10^k in [10⁹, 10¹⁰)
    if (k > 22 || k < -22) return fmt::format_to(p, "{:.10g}", v);
    m = k >= 0 ? a * kPow10[k] : a / kPow10[-k];
    if (m < 1e9) {
      --X;
    } else if (m >= 1e10) {
      ++X;
    } else {
      break;
    }
  }
  if (!(m >= 1e9 && m < 1e10)) return fmt::format_to(p, "{:.10g}", v);
  auto digits = static_cast<std::uint64_t>(m);
  const double rest = m - static_cast<double>(digits);
  if (std::abs(rest - 0.5) < 1e-5) return fmt::format_to(p, "{:.10g}", v);  // near a tie
  digits += rest > 0.5 ? 1 : 0;
  if (digits == 10000000000ULL) {  // rounded up to the next power of ten
    digits = 1000000000ULL;
    ++X;
  }
  // The ten digits; nd of them are left once the trailing zeros are dropped (%g without '#').
  char d[32] = {};
  put5(d, static_cast<std::uint32_t>(digits / 100000));
  put5(d + 5, static_cast<std::uint32_t>(digits % 100000));
  int nd = 10;
  while (nd > 1 && d[nd - 1] == '0') --nd;
  *p = '-';
  p += v < 0.0 ? 1 : 0;
  if (X >= 10 || X < -4) {
    // Scientific: d.ddde±XX (at least two exponent digits).
    *p++ = d[0];
    if (nd > 1) {
      *p++ = '.';
      std::memcpy(p, d + 1, 9);
      p += nd - 1;
    }
    *p++ = 'e';
    *p++ = X < 0 ? '-' : '+';
    const int ex = X < 0 ? -X : X;
    if (ex >= 100) *p++ = static_cast<char>('0' + ex / 100);
    put2(p, static_cast<std::uint32_t>(ex % 100));
    return p + 2;
  }
  if (X >= 0) {
    // Fixed, X + 1 integer digits: all ten digits, then the fraction moved one to the right.
    std::memcpy(p, d, 16);
    std::memcpy(p + X + 2, d + X + 1, 9);
    p[X + 1] = '.';
    return p + (nd > X + 1 ? nd + 1 : X + 1);
  }
  // Fixed below one: 0.000ddd.
  std::memcpy(p, "0.0000", 6);
  std::memcpy(p + 1 - X, d, 10);
  return p + 1 - X + nd;
}

}  // namespace

void CsvLogWriter::row(const double* values, std::size_t count) {
  // A value takes at most 25 characters, and write_g10 may scribble 24 bytes past a value's
  // start; flush first if a row might not fit.
  if (used_ + count * 26 + 32 > buf_.size()) write_buffer();
  char* p = buf_.data() + used_;
  for (std::size_t i = 0; i < count; ++i) {
    if (i) *p++ = ',';
    p = write_g10(p, values[i]);  // 10 significant digits, as fmt's "{:.10g}"
  }
  *p++ = '\n';
  used_ = static_cast<std::size_t>(p - buf_.data());
}

void CsvLogWriter::end() {
  if (!file_) return;
  write_buffer();
  if (std::fclose(file_) != 0 && !failed_) {
    failed_ = true;
    errno_ = errno;
  }
  file_ = nullptr;
  if (failed_) throw std::runtime_error(path_ + ": write failed: " + std::strerror(errno_));
}

}  // namespace cadapt
