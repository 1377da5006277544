C     The declarations Abaqus' own ABA_PARAM.INC makes on 64-bit Linux, so
C     that UMATs written for Abaqus compile unchanged.
      IMPLICIT REAL*8(A-H,O-Z)
      PARAMETER (NPRECD=2)
