C     The test UMATs of the Abaqus UMAT host (abaqus/umat_law.h), in the
C     fixed form and with the declarations Abaqus users write. One UMAT that
C     chooses by the material name CMNAME, as a user's UMAT library does:
C
C     ELASTIC   isotropic linear elasticity: PROPS(1) = E, PROPS(2) = nu;
C               any NDI, NSHR (engineering shears); SSE accumulated with the
C               trapezoidal rule.
C     VONMISES  small-strain von Mises plasticity with linear isotropic
C               hardening, radial return and its consistent tangent:
C               PROPS = E, nu, sigma_y0, H (d sigma_y / d eps_p);
C               STATEV(1) = eps_p, STATEV(2..1+NTENS) = plastic strain
C               (engineering shears), NSTATV >= 1 + NTENS, further STATEV
C               left as they are.
C     CUT       ELASTIC that asks for a smaller increment (PNEWDT = 0.5)
C               whenever a strain increment component exceeds PROPS(3) in
C               magnitude, leaving the state as it came; it counts the
C               increments it accepts in STATEV(1) (when NSTATV >= 1).
C     NAN       ELASTIC that writes NaN into STRESS(1) at element PROPS(3)
C               and integration point PROPS(4) (0: every one).
C     ABI       a probe of the calling convention: DDSDDE(I, J) =
C               PROPS(1) (1 + 10 I + J), non-symmetric, STRESS += DDSDDE
C               DSTRAN, and what it received in STATEV(1..18) (those beyond
C               NSTATV not written): 1 LEN(CMNAME), 2 LEN_TRIM(CMNAME),
C               3 NDI, 4 NSHR, 5 NTENS, 6 NOEL, 7 NPT, 8 KINC, 9 JSTEP(1),
C               10 CELENT, 11 COORDS(1), 12 COORDS(2), 13 DTIME, 14 TIME(2),
C               15 NPROPS, 16 DFGRD1(1,2), 17 DROT(1,1), 18 STRAN(1).
C     Any other name refuses the increment (PNEWDT = 0.25).
      SUBROUTINE UMAT(STRESS,STATEV,DDSDDE,SSE,SPD,SCD,
     1 RPL,DDSDDT,DRPLDE,DRPLDT,
     2 STRAN,DSTRAN,TIME,DTIME,TEMP,DTEMP,PREDEF,DPRED,CMNAME,
     3 NDI,NSHR,NTENS,NSTATV,PROPS,NPROPS,COORDS,DROT,PNEWDT,
     4 CELENT,DFGRD0,DFGRD1,NOEL,NPT,LAYER,KSPT,JSTEP,KINC)
      INCLUDE 'aba_param.inc'
C     assumed length: LEN(CMNAME) below is the hidden length the host passed
      CHARACTER*(*) CMNAME
      DIMENSION STRESS(NTENS),STATEV(NSTATV),
     1 DDSDDE(NTENS,NTENS),DDSDDT(NTENS),DRPLDE(NTENS),
     2 STRAN(NTENS),DSTRAN(NTENS),TIME(2),PREDEF(1),DPRED(1),
     3 PROPS(NPROPS),COORDS(3),DROT(3,3),DFGRD0(3,3),DFGRD1(3,3),
     4 JSTEP(4)
      DIMENSION REPORT(18)
      IF (CMNAME(1:7) .EQ. 'ELASTIC') THEN
        CALL ELASTIC(STRESS, DDSDDE, SSE, DSTRAN, PROPS, NDI, NTENS)
      ELSE IF (CMNAME(1:8) .EQ. 'VONMISES') THEN
        CALL VON_MISES(STRESS, STATEV, DDSDDE, DSTRAN, PROPS, NDI,
     1    NTENS, NSTATV, PNEWDT)
      ELSE IF (CMNAME(1:3) .EQ. 'CUT') THEN
        DO I = 1, NTENS
          IF (ABS(DSTRAN(I)) .GT. PROPS(3)) THEN
            CALL ELASTIC_TANGENT(PROPS(1), PROPS(2), NDI, NTENS, DDSDDE)
            PNEWDT = 0.5D0
            RETURN
          END IF
        END DO
        CALL ELASTIC(STRESS, DDSDDE, SSE, DSTRAN, PROPS, NDI, NTENS)
        IF (NSTATV .GE. 1) STATEV(1) = STATEV(1) + 1.D0
      ELSE IF (CMNAME(1:3) .EQ. 'NAN') THEN
        CALL ELASTIC(STRESS, DDSDDE, SSE, DSTRAN, PROPS, NDI, NTENS)
        IF ((NINT(PROPS(3)) .EQ. 0 .OR. NINT(PROPS(3)) .EQ. NOEL) .AND.
     1      (NINT(PROPS(4)) .EQ. 0 .OR. NINT(PROPS(4)) .EQ. NPT)) THEN
          ZERO = 0.D0
          STRESS(1) = ZERO / ZERO
        END IF
      ELSE IF (CMNAME(1:3) .EQ. 'ABI') THEN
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
      ELSE
        PNEWDT = 0.25D0
      END IF
      RETURN
      END
C
C     The isotropic elastic DDSDDE for NDI direct and NTENS - NDI shear
C     components.
      SUBROUTINE ELASTIC_TANGENT(E, ANU, NDI, NTENS, DDSDDE)
      INCLUDE 'aba_param.inc'
      DIMENSION DDSDDE(NTENS, NTENS)
      G = E / (2.D0 * (1.D0 + ANU))
      ALAM = E * ANU / ((1.D0 + ANU) * (1.D0 - 2.D0 * ANU))
      DO I = 1, NTENS
        DO J = 1, NTENS
          DDSDDE(I, J) = 0.D0
        END DO
      END DO
      DO I = 1, NDI
        DO J = 1, NDI
          DDSDDE(I, J) = ALAM
        END DO
        DDSDDE(I, I) = ALAM + 2.D0 * G
      END DO
      DO I = NDI + 1, NTENS
        DDSDDE(I, I) = G
      END DO
      RETURN
      END
C
C     ELASTIC: STRESS += DDSDDE DSTRAN, SSE by the trapezoidal rule.
      SUBROUTINE ELASTIC(STRESS, DDSDDE, SSE, DSTRAN, PROPS, NDI, NTENS)
      INCLUDE 'aba_param.inc'
      DIMENSION STRESS(NTENS), DDSDDE(NTENS, NTENS), DSTRAN(NTENS),
     1 PROPS(2), OLD(6)
      CALL ELASTIC_TANGENT(PROPS(1), PROPS(2), NDI, NTENS, DDSDDE)
      DO I = 1, NTENS
        OLD(I) = STRESS(I)
        DO J = 1, NTENS
          STRESS(I) = STRESS(I) + DDSDDE(I, J) * DSTRAN(J)
        END DO
      END DO
      DO I = 1, NTENS
        SSE = SSE + 0.5D0 * (OLD(I) + STRESS(I)) * DSTRAN(I)
      END DO
      RETURN
      END
C
C     VONMISES: radial return with linear isotropic hardening.
      SUBROUTINE VON_MISES(STRESS, STATEV, DDSDDE, DSTRAN, PROPS, NDI,
     1 NTENS, NSTATV, PNEWDT)
      INCLUDE 'aba_param.inc'
      DIMENSION STRESS(NTENS), STATEV(NSTATV), DDSDDE(NTENS, NTENS),
     1 DSTRAN(NTENS), PROPS(4), S(6), ENORM(6)
      E = PROPS(1)
      ANU = PROPS(2)
      SY0 = PROPS(3)
      H = PROPS(4)
      G = E / (2.D0 * (1.D0 + ANU))
      BULK = E / (3.D0 * (1.D0 - 2.D0 * ANU))
      IF (NSTATV .LT. 1 + NTENS) THEN
        PNEWDT = 0.25D0
        RETURN
      END IF
C     elastic predictor
      CALL ELASTIC_TANGENT(E, ANU, NDI, NTENS, DDSDDE)
      DO I = 1, NTENS
        DO J = 1, NTENS
          STRESS(I) = STRESS(I) + DDSDDE(I, J) * DSTRAN(J)
        END DO
      END DO
      P = 0.D0
      DO I = 1, NDI
        P = P + STRESS(I) / 3.D0
      END DO
C     the deviator; plane strain (NDI = 3) has S33 among the direct ones
      SS = 0.D0
      DO I = 1, NTENS
        S(I) = STRESS(I)
        IF (I .LE. NDI) THEN
          S(I) = S(I) - P
          SS = SS + S(I) * S(I)
        ELSE
          SS = SS + 2.D0 * S(I) * S(I)
        END IF
      END DO
      Q = SQRT(1.5D0 * SS)
      EP = STATEV(1)
      F = Q - (SY0 + H * EP)
      IF (F .LE. 0.D0) RETURN
C     radial return
      DEP = F / (3.D0 * G + H)
      FAC = 1.D0 - 3.D0 * G * DEP / Q
      DO I = 1, NTENS
        ENORM(I) = S(I) / SQRT(SS)
        DPL = 1.5D0 * DEP * S(I) / Q
        IF (I .GT. NDI) DPL = 2.D0 * DPL
        STATEV(1 + I) = STATEV(1 + I) + DPL
        S(I) = FAC * S(I)
        STRESS(I) = S(I)
        IF (I .LE. NDI) STRESS(I) = S(I) + P
      END DO
      STATEV(1) = EP + DEP
C     consistent tangent (Simo & Hughes): K 1x1 + 2G theta Idev
C     - 2G thetab n x n, with shear columns for engineering strains
      THETA = FAC
      THETAB = 1.D0 / (1.D0 + H / (3.D0 * G)) - (1.D0 - THETA)
      DO I = 1, NTENS
        DO J = 1, NTENS
          D = -2.D0 * G * THETAB * ENORM(I) * ENORM(J)
          IF (I .LE. NDI .AND. J .LE. NDI) THEN
            D = D + BULK - 2.D0 * G * THETA / 3.D0
            IF (I .EQ. J) D = D + 2.D0 * G * THETA
          ELSE IF (I .EQ. J) THEN
            D = D + G * THETA
          END IF
          DDSDDE(I, J) = D
        END DO
      END DO
      RETURN
      END
