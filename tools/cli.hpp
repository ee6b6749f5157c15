#pragma once
// The twinbench command line (tools/cli.cpp): parses the arguments and runs the verb.

namespace twinbench {

/// Exit status: the verb's (0, or 3 for a failed --verify), 2 for a bad command line, a bad
/// scenario or an unreadable record file, 1 for any other error.
int RunCommandLine(int argc, char** argv);

}  // namespace twinbench
