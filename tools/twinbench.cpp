// twinbench: verification of a humanoid robot's arm kinematics by 3D registration, on a
// simulated twin. The verbs are library calls (twinbench_tools); this is their front end.
#include <malloc.h>

#include "tools/cli.hpp"

int main(int argc, char** argv) {
  // Every pose allocates and frees the same few MB of images, disparities and clouds. By
  // default glibc maps blocks over 128 kB afresh and returns them at free, so each pose paid
  // for their page faults again (in this VM ~7 % of a campaign's samples were the kernel's).
  // Kept in the heap, they are reused: the default campaign's CPU 7.9 -> 7.5 s, its wall
  // time 4.30 -> 4.09 s on 2 threads.
  mallopt(M_MMAP_THRESHOLD, 32 << 20);  // the largest glibc allows on 64-bit
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  mallopt(M_TOP_PAD, 16 << 20);
  return twinbench::RunCommandLine(argc, argv);
}
