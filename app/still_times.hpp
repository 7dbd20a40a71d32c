#pragma once
/// @file still_times.hpp
/// The simulated times a still is asked for, as `render --at` and
/// `snapshot --at` take them: "7.48,12,30.5", seconds. The image of time t
/// is named after verify::FormatSnapshotTime(t) (rounded to the
/// microsecond), and the still shows exactly the time its name states.

#include <string>
#include <vector>

namespace uavform::app {

/// The syntax alone: finite decimal numbers separated by commas. Throws
/// BadInput naming the entry that is not one.
std::vector<double> ParseTimes(const std::string& option, const std::string& at);

/// The times of at, each within [t_begin_s, t_end_s] (1 ns of slack) and
/// rounded as its image name; BadInput for a time outside the run or two
/// times that round to one name. option names the source in messages.
std::vector<double> TimesInRun(const std::string& option, const std::string& at, double t_begin_s, double t_end_s);

}  // namespace uavform::app
