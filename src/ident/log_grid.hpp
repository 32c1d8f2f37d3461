#pragma once
// Internal: the time base of a log as read (log_grid.cpp).

#include <string>

#include "cadapt/ident/log_data.hpp"

namespace cadapt::detail {

// A log of one spacing (to 1e-4 relative) with no stale row stays as read; otherwise its rows
// are put on the grid of their nominal period (docs/identification.md, "Time base"). Throws
// LogError naming the row for what cannot be placed.
void build_time_base(const std::string& file, LogData& log, const TimeBaseOptions& opt);

}  // namespace cadapt::detail
