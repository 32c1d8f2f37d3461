#pragma once
// Progress of a long command on stderr: on a terminal a bar with the time left, redrawn in place;
// otherwise (a pipe, a log file) one line every few seconds. Nothing for the first second, so
// short commands print nothing; nothing at all with --quiet (an empty function).

#include <functional>
#include <string>

namespace cadapt::app {

/// A function to tell the fraction done (0 … 1); empty when `quiet`. `label` starts each line.
std::function<void(double fraction)> command_progress(const std::string& label, bool quiet);

}  // namespace cadapt::app
