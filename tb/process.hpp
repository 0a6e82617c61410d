// Running a helper program (the plot scripts) from the testbench's binaries.
#pragma once

#include <string>
#include <vector>

namespace clothsoc::tb {

// Runs argv[0] with argv, without a shell (no quoting to get wrong), and waits
// for it. Returns its exit status, or -1 if it could not be started or did not
// exit normally. quiet_stdout: its standard output goes to /dev/null.
int run_program(const std::vector<std::string>& argv, bool quiet_stdout = false);

} // namespace clothsoc::tb
