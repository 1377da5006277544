// cosserat-dem: discrete-element tests and the DEM -> continuum link.
#include "dem/app/run.h"

#include <cstdlib>
#include <unistd.h>

int main(int argc, char** argv)
{
  // Waiting OpenMP threads should sleep, not spin: on a machine shared with
  // other jobs, spinning threads take the cores from the working ones and a
  // run becomes ten times slower. The runtime reads the policy when it is
  // loaded, so the program restarts itself once with the variable set.
  if (std::getenv("OMP_WAIT_POLICY") == nullptr)
  {
    setenv("OMP_WAIT_POLICY", "passive", 1);
    execv("/proc/self/exe", argv);
    // Fall through if re-executing is not possible.
  }
  return cosserat::dem::cosserat_dem_main(argc, argv);
}
