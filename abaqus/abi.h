#pragma once
/**
 * @file
 * The calling convention of Abaqus' user subroutines UMAT and UEL, as a C++
 * host or library sees them (Fortran: every argument by reference, arrays in
 * column-major order, REAL*8 = double, INTEGER = int).
 *
 * A CHARACTER argument (UMAT's CHARACTER*80 CMNAME) adds a hidden length
 * argument after the last listed one. gfortran (since version 8) and Intel
 * Fortran on x86-64 Linux pass it by value as a 64-bit integer; an older
 * compiler that reads a 32-bit int finds the same value in the low half of
 * the 64-bit slot. UEL has no CHARACTER argument and no hidden one.
 *
 * The component order is Abaqus': direct components first, then the
 * engineering shears. Plane strain: NDI = 3, NSHR = 1, (11, 22, 33, 12);
 * three-dimensional: NDI = 3, NSHR = 3, (11, 22, 33, 12, 13, 23).
 */

#include <cstddef>

namespace cosserat::abaqus
{
/// Type of the hidden length of a CHARACTER argument.
using FortranLength = std::size_t;

/// Length of CMNAME (CHARACTER*80).
inline constexpr FortranLength cmname_length = 80;

extern "C"
{
  /// SUBROUTINE UMAT(STRESS, STATEV, DDSDDE, SSE, SPD, SCD, RPL, DDSDDT,
  /// DRPLDE, DRPLDT, STRAN, DSTRAN, TIME, DTIME, TEMP, DTEMP, PREDEF, DPRED,
  /// CMNAME, NDI, NSHR, NTENS, NSTATV, PROPS, NPROPS, COORDS, DROT, PNEWDT,
  /// CELENT, DFGRD0, DFGRD1, NOEL, NPT, LAYER, KSPT, JSTEP, KINC), and the
  /// hidden length of CMNAME. JSTEP(4) (step, procedure, NLGEOM,
  /// perturbation) is what older UMATs declare as KSTEP: the step number
  /// comes first.
  typedef void UmatFunction(double* stress, double* statev, double* ddsdde, double* sse,
                            double* spd, double* scd, double* rpl, double* ddsddt,
                            double* drplde, double* drpldt, const double* stran,
                            const double* dstran, const double* time, const double* dtime,
                            const double* temp, const double* dtemp, const double* predef,
                            const double* dpred, const char* cmname, const int* ndi,
                            const int* nshr, const int* ntens, const int* nstatv,
                            const double* props, const int* nprops, const double* coords,
                            const double* drot, double* pnewdt, const double* celent,
                            const double* dfgrd0, const double* dfgrd1, const int* noel,
                            const int* npt, const int* layer, const int* kspt,
                            const int* jstep, const int* kinc, FortranLength cmname_len);

  /// SUBROUTINE UEL(RHS, AMATRX, SVARS, ENERGY, NDOFEL, NRHS, NSVARS, PROPS,
  /// NPROPS, COORDS, MCRD, NNODE, U, DU, V, A, JTYPE, TIME, DTIME, KSTEP,
  /// KINC, JELEM, PARAMS, NDLOAD, JDLTYP, ADLMAG, PREDEF, NPREDF, LFLAGS,
  /// MLVARX, DDLMAG, MDLOAD, PNEWDT, JPROPS, NJPROP, PERIOD).
  /// RHS(MLVARX, NRHS), AMATRX(NDOFEL, NDOFEL), COORDS(MCRD, NNODE),
  /// DU(MLVARX, NRHS), PREDEF(2, NPREDF, NNODE), ENERGY(8), LFLAGS(5).
  typedef void UelFunction(double* rhs, double* amatrx, double* svars, double* energy,
                           const int* ndofel, const int* nrhs, const int* nsvars,
                           const double* props, const int* nprops, const double* coords,
                           const int* mcrd, const int* nnode, const double* u,
                           const double* du, const double* v, const double* a,
                           const int* jtype, const double* time, const double* dtime,
                           const int* kstep, const int* kinc, const int* jelem,
                           const double* params, const int* ndload, const int* jdltyp,
                           const double* adlmag, const double* predef, const int* npredf,
                           const int* lflags, const int* mlvarx, const double* ddlmag,
                           const int* mdload, double* pnewdt, const int* jprops,
                           const int* njprop, const double* period);
}

/// Meaning of LFLAGS(3), the request of a UEL call.
enum UelRequest : int
{
  uel_residual_and_jacobian = 1, ///< RHS and AMATRX
  uel_jacobian = 2,              ///< AMATRX only
  uel_residual = 5               ///< RHS only
};
} // namespace cosserat::abaqus
