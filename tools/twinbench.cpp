// twinbench: verification of a humanoid robot's arm kinematics by 3D registration, on a
// simulated twin. The verbs are library calls (twinbench_tools); this is their front end.
#include "tools/cli.hpp"

int main(int argc, char** argv) { return twinbench::RunCommandLine(argc, argv); }
