C     UMAT_VM: small-strain von Mises plasticity with linear isotropic
C     hardening, radial return and its consistent tangent, for the tests
C     of the Abaqus UMAT host against closed-form solutions.
C
C     PROPS(1) = E, PROPS(2) = nu, PROPS(3) = initial yield stress sigma_y0,
C     PROPS(4) = hardening modulus H (d sigma_y / d eps_p).
C     STATEV(1) = equivalent plastic strain eps_p, STATEV(2..1+NTENS) =
C     plastic strain (engineering shears); NSTATV >= 1 + NTENS; further
C     state variables are left as they are.
      SUBROUTINE UMAT_VM(STRESS,STATEV,DDSDDE,SSE,SPD,SCD,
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
      DIMENSION S(6), ENORM(6)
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
C     a plane-strain NDI = 3 call has S33 among the direct components
      Q = SQRT(1.5D0 * SS)
      EP = STATEV(1)
      F = Q - (SY0 + H * EP)
      IF (F .LE. 0.D0) RETURN
C     radial return
      DEP = F / (3.D0 * G + H)
      FAC = 1.D0 - 3.D0 * G * DEP / Q
      DO I = 1, NTENS
        ENORM(I) = S(I) / SQRT(SS)
        S(I) = FAC * S(I)
        STRESS(I) = S(I)
        IF (I .LE. NDI) STRESS(I) = S(I) + P
        DPL = 1.5D0 * DEP * ENORM(I) * SQRT(SS) / Q
        IF (I .GT. NDI) DPL = 2.D0 * DPL
        STATEV(1 + I) = STATEV(1 + I) + DPL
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
