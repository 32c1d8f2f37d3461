#include "cadapt/io/input_file.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace cadapt {
namespace {

// "256 KiB", "16 MiB", "2 GiB" for a bound that is a whole number of them.
std::string binary_size(std::uintmax_t bytes) {
  for (const auto& [unit, name] : {std::pair<std::uintmax_t, const char*>{1u << 30, "GiB"},
                                   {1u << 20, "MiB"},
                                   {1u << 10, "KiB"}}) {
    if (bytes >= unit && bytes % unit == 0) return fmt::format(" ({} {})", bytes / unit, name);
  }
  return "";
}

// What a file that is not a regular file is, for the message.
const char* file_type(mode_t mode) {
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "a special file";
}

}  // namespace

std::string printable_name(std::string_view name) {
  std::string out;
  for (const char ch : name) {
    const auto u = static_cast<unsigned char>(ch);
    out += u < 0x20 || u == 0x7f ? fmt::format("\\x{:02x}", u) : std::string(1, ch);
  }
  return out;
}

InputFile::InputFile(const std::filesystem::path& path, std::string_view kind,
                     std::uintmax_t max_bytes)
    : shown_(printable_name(path.native())), kind_(kind), max_bytes_(max_bytes) {
  const std::string bound = fmt::format("{}s are regular files of at most {} bytes{}", kind_,
                                        max_bytes_, binary_size(max_bytes_));
  if (path.native().find('\0') != std::string::npos) {
    fail(fmt::format("the name has a NUL character; {}", bound));
  }
  // O_NONBLOCK: opening a FIFO without a writer (or a device) must not wait; it is refused below.
  fd_ = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
  if (fd_ < 0) fail(fmt::format("cannot open the {}: {}", kind_, std::strerror(errno)));
  struct stat st {};
  if (::fstat(fd_, &st) != 0) {
    const int e = errno;
    ::close(fd_);
    fd_ = -1;
    fail(fmt::format("cannot read the {}: {}", kind_, std::strerror(e)));
  }
  // The destructor does not run for a throwing constructor: close before each refusal.
  const auto refuse = [&](const std::string& what) {
    ::close(fd_);
    fd_ = -1;
    fail(what);
  };
  if (S_ISDIR(st.st_mode)) refuse(fmt::format("is a folder, not a regular file; {}", bound));
  if (!S_ISREG(st.st_mode)) {
    refuse(fmt::format("{}, not a regular file; {}", file_type(st.st_mode), bound));
  }
  size_ = static_cast<std::uintmax_t>(st.st_size);
  if (size_ > max_bytes_) refuse(fmt::format("{} bytes; {}", size_, bound));
}

InputFile::~InputFile() {
  if (fd_ >= 0) ::close(fd_);
}

void InputFile::fail(std::string_view what) const {
  throw InputFileError(fmt::format("{}: {}", shown_, what));
}

std::size_t InputFile::read_some(char* buffer, std::size_t size) {
  for (;;) {
    const ssize_t r = ::read(fd_, buffer, size);
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) fail(fmt::format("cannot read the {}: {}", kind_, std::strerror(errno)));
    read_ += static_cast<std::uintmax_t>(r);
    if (read_ > max_bytes_) {
      // A regular file checked at open grows while it is read (or has no size, as /proc's).
      fail(fmt::format("more than {} bytes (it grew while read); {}s are at most {} bytes{}",
                       max_bytes_, kind_, max_bytes_, binary_size(max_bytes_)));
    }
    return static_cast<std::size_t>(r);
  }
}

std::string InputFile::read_all() {
  // The size at open, plus one byte to see the end (a file of size 0 may still have contents).
  std::string text(static_cast<std::size_t>(std::min(size_, max_bytes_)) + 1, '\0');
  std::size_t used = 0;
  for (;;) {
    if (used == text.size()) {
      const auto cap = static_cast<std::size_t>(max_bytes_) + 1;
      text.resize(std::min(cap, std::max<std::size_t>(2 * text.size(), 4096)));
    }
    const std::size_t r = read_some(text.data() + used, text.size() - used);
    if (r == 0) break;
    used += r;
  }
  text.resize(used);
  return text;
}

std::string read_input_file(const std::filesystem::path& path, std::string_view kind,
                            std::uintmax_t max_bytes) {
  InputFile in(path, kind, max_bytes);
  return in.read_all();
}

}  // namespace cadapt
