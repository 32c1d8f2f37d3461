#pragma once
// Progress of a long command on stderr: on a terminal a bar with the time left, redrawn in place;
// otherwise (a pipe, a log file) one line every few seconds. Nothing for the first second, so
// short commands print nothing; nothing at all with --quiet (an empty function).

#include <functional>
#include <string>

namespace cadapt::app {

/// A function to tell the fraction done (0 … 1); empty when `quiet`. `label` starts each line.
std::function<void(double fraction)> command_progress(const std::string& label, bool quiet);

/// What command_progress does, on any clock and output (the tests' fakes): `now` gives the seconds
/// since some start, `write` takes each piece of text, `terminal` chooses the bar over lines.
std::function<void(double fraction)> make_progress(const std::string& label, bool terminal,
                                                   std::function<double()> now,
                                                   std::function<void(const std::string&)> write);

}  // namespace cadapt::app
