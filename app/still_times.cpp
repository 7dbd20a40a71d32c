// Times of stills: parsed strictly, checked against the run, named.

#include "app/still_times.hpp"


#include "app/cli.hpp"
#include "verify/snapshot_manifest.hpp"

namespace uavform::app {

namespace {
constexpr double kTimeSlack_s = 1e-9;  // a time this far outside the run still counts as its end
}

std::vector<double> ParseTimes(const std::string& option, const std::string& at) {
  std::vector<double> out;
  size_t k = 0;
  for (size_t from = 0;; ++k) {
    const size_t comma = at.find(',', from);
    const std::string item = at.substr(from, comma == std::string::npos ? std::string::npos : comma - from);
    const std::optional<double> t = ParseFiniteDecimal(item);
    if (!t) {
      throw BadInput(option + ": \"" + item + "\" (entry " + std::to_string(k + 1) + " of \"" + at +
                     "\") is not a time in seconds; give finite numbers separated by commas, e.g. " + option +
                     " 0,10,30.5");
    }
    out.push_back(*t);
    if (comma == std::string::npos) return out;
    from = comma + 1;
  }
}

std::vector<double> TimesInRun(const std::string& option, const std::string& at, double t_begin_s, double t_end_s) {
  std::vector<double> out;
  for (double t : ParseTimes(option, at)) {
    if (t < t_begin_s - kTimeSlack_s || t > t_end_s + kTimeSlack_s) {
      throw BadInput(option + " " + FormatNumber(t) + ": outside the run (the run spans " +
                     verify::FormatSnapshotTime(t_begin_s) + " to " + verify::FormatSnapshotTime(t_end_s) + " s)");
    }
    const double named = std::stod(verify::FormatSnapshotTime(t));
    for (double o : out) {
      if (o == named) {
        throw BadInput(option + ": two times round to " + verify::FormatSnapshotTime(t) +
                       " s, which names their images (times are rounded to the microsecond)");
      }
    }
    out.push_back(named);
  }
  return out;
}

}  // namespace uavform::app
