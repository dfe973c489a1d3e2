// Running the report tool, tools/report/crowd_report.py, with Python 3: `crowdsim report`
// and, at the end of a sweep, `crowdsim sweep` (its sweep_report.html). In report.cpp.
#pragma once

#include <string>
#include <vector>

namespace crowd::app {

/// Runs the report tool (where the other shipped files are, app/data_dir.h) with the Python
/// 3 that has matplotlib on `args`, the script's own arguments; it writes to this process's
/// stdout and stderr. Returns its exit status (128 + N when killed by signal N), or 1 after
/// a message that starts with `who` when the script or Python cannot be run.
int runReportTool(const std::vector<std::string>& args, const char* who);

} // namespace crowd::app
