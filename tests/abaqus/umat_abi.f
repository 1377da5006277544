C     UMAT_ABI: a probe of the calling convention for the host's ABI tests.
C     It reports what it received in STATEV (when NSTATV >= 12) and returns
C     a non-symmetric DDSDDE whose transpose would be detected:
C       DDSDDE(I, J) = PROPS(1) * (1 + 10 I + J),  STRESS += DDSDDE DSTRAN.
C     STATEV: 1 LEN(CMNAME), 2 the position of the last character of
C     CMNAME that is not blank, 3 NDI, 4 NSHR, 5 NTENS, 6 NOEL, 7 NPT,
C     8 KINC, 9 JSTEP(1), 10 CELENT, 11 COORDS(1), 12 COORDS(2),
C     13 DTIME, 14 TIME(2), 15 NPROPS, 16 DFGRD1(1,2), 17 DROT(1,1),
C     18 STRAN(1) (those beyond NSTATV are not written).
      SUBROUTINE UMAT_ABI(STRESS,STATEV,DDSDDE,SSE,SPD,SCD,
     1 RPL,DDSDDT,DRPLDE,DRPLDT,
     2 STRAN,DSTRAN,TIME,DTIME,TEMP,DTEMP,PREDEF,DPRED,CMNAME,
     3 NDI,NSHR,NTENS,NSTATV,PROPS,NPROPS,COORDS,DROT,PNEWDT,
     4 CELENT,DFGRD0,DFGRD1,NOEL,NPT,LAYER,KSPT,JSTEP,KINC)
      INCLUDE 'aba_param.inc'
      CHARACTER*80 CMNAME
      DIMENSION STRESS(NTENS),STATEV(NSTATV),
     1 DDSDDE(NTENS,NTENS),DDSDDT(NTENS),DRPLDE(NTENS),
     2 STRAN(NTENS),DSTRAN(NTENS),TIME(2),PREDEF(1),DPRED(1),
     3 PROPS(NPROPS),COORDS(3),DROT(3,3),DFGRD0(3,3),DFGRD1(3,3),
     4 JSTEP(4)
      DIMENSION REPORT(18)
      DO I = 1, NTENS
        DO J = 1, NTENS
          DDSDDE(I, J) = PROPS(1) * (1.D0 + 10.D0 * I + J)
        END DO
      END DO
      DO I = 1, NTENS
        DO J = 1, NTENS
          STRESS(I) = STRESS(I) + DDSDDE(I, J) * DSTRAN(J)
        END DO
      END DO
      REPORT(1) = LEN(CMNAME)
      REPORT(2) = LEN_TRIM(CMNAME)
      REPORT(3) = NDI
      REPORT(4) = NSHR
      REPORT(5) = NTENS
      REPORT(6) = NOEL
      REPORT(7) = NPT
      REPORT(8) = KINC
      REPORT(9) = JSTEP(1)
      REPORT(10) = CELENT
      REPORT(11) = COORDS(1)
      REPORT(12) = COORDS(2)
      REPORT(13) = DTIME
      REPORT(14) = TIME(2)
      REPORT(15) = NPROPS
      REPORT(16) = DFGRD1(1, 2)
      REPORT(17) = DROT(1, 1)
      REPORT(18) = STRAN(1)
      DO I = 1, MIN(NSTATV, 18)
        STATEV(I) = REPORT(I)
      END DO
      RETURN
      END
