#pragma once
/// @file input_file.hpp
/// The one way cadapt opens a file a user names (a configuration, a URDF, an MJCF, a CSV log):
/// a regular file, checked on the open descriptor, read no further than a bound for its kind.
///
/// A FIFO, a device (/dev/zero, a terminal), a socket or a folder is refused at once, without
/// blocking on it or reading it: the file is opened with O_NONBLOCK and fstat() tells what it is
/// (so no other file can take its place between the check and the read, as it could after a
/// stat() of the name). A file larger than the bound is refused before it is read, and the read
/// stops one byte past the bound if the file grows meanwhile. A name with a NUL character (which
/// the system would cut there, opening another file) is refused too.
///
/// The target cadapt::input has no dependency, so that every layer that reads a file (model's
/// URDF loader, sim's MuJoCo plant, io's CSV reader, config) uses it.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

namespace cadapt {

/// An input file that cannot be read (bad input: the command line's exit status 2). what() is
/// one line "<file>: <what was found>; <what is expected>", the file name with control
/// characters shown as \xNN.
struct InputFileError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

/// A regular file opened for reading (see the file comment). Not copyable; closes on destruction.
class InputFile {
 public:
  /// Opens `path` as a `kind` of file (named in messages: "configuration file", "URDF file")
  /// of at most `max_bytes`. Throws InputFileError if it is missing, unreadable, not a regular
  /// file, larger than `max_bytes` or its name has a NUL character.
  InputFile(const std::filesystem::path& path, std::string_view kind, std::uintmax_t max_bytes);
  ~InputFile();
  InputFile(const InputFile&) = delete;
  InputFile& operator=(const InputFile&) = delete;

  /// Reads up to `size` bytes into `buffer`; 0 at the end of the file. Throws InputFileError on
  /// a read error or once more than the bound has been read (a file that grew).
  std::size_t read_some(char* buffer, std::size_t size);
  /// The rest of the file (at most the bound). Throws as read_some.
  std::string read_all();

  /// Throws InputFileError "<file>: <what>".
  [[noreturn]] void fail(std::string_view what) const;
  /// The file's name as messages show it (control characters as \xNN).
  const std::string& shown_name() const { return shown_; }
  /// Its size when it was opened [bytes].
  std::uintmax_t size() const { return size_; }

 private:
  std::string shown_, kind_;
  int fd_ = -1;
  std::uintmax_t max_bytes_ = 0, size_ = 0, read_ = 0;
};

/// The whole of the file at `path` as an InputFile reads it.
std::string read_input_file(const std::filesystem::path& path, std::string_view kind,
                            std::uintmax_t max_bytes);

/// `name` with control characters (and NUL) shown as \xNN, for a one-line message.
std::string printable_name(std::string_view name);

}  // namespace cadapt
