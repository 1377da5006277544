// cosserat-dem: discrete-element tests and the DEM -> continuum link.
#include "dem/app/run.h"

int main(int argc, char** argv) { return cosserat::dem::cosserat_dem_main(argc, argv); }
