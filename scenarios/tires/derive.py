"""Derives the Magic Formula 6.1 property files of this folder from Burckhardt's friction curves.

Each file is the Magic Formula tyre that best reproduces, in least squares, the paper's Burckhardt
curve of one road surface (Table 1 of "Coupled longitudinal-vertical dynamics of in-wheel-motor
electric vehicles..." as iwmsim corrects it):

- pure longitudinal slip: F_x0/F_z = mu_B(lambda) at lambda = -kappa in [0, 1], at the nominal
  load (PCX1, PDX1, PKX1, PEX1; no load, pressure or camber terms: Burckhardt's curve has none);
- pure side slip: the isotropic Burckhardt tyre, whose lateral slip is tan(alpha) (the Magic
  Formula's alpha*), has the same curve, so the lateral coefficients equal the longitudinal ones;
  PKY4 = 1 and PKY2 = 10 keep the cornering stiffness within 1.1 % of proportional to the load up
  to 1.5 times the nominal load, as K_x is;
- combined slip: the isotropic tyre's resultant slip s = sqrt(kappa^2 + tan^2 alpha), with
  F_x = -mu_B(s) F_z kappa / s, fitted by G_xalpha (RBX1, RBX2, RCX1, REX1) over kappa in
  [0.01, 1] and alpha in [0, 0.35] rad; G_ykappa takes the same numbers by symmetry.

The aligning and overturning moments are zero (Burckhardt's model has none); rolling resistance
is iwmsim's f_r = 0.013 (QSY1, QSY7 = 1), the vertical stiffness and the radius the paper's
(k_t = 220 kN/m; R0 = R_e + F_z0/k_t and FREFF = 1, so that the effective rolling radius at the
nominal load is the paper's R_e = 0.316 m).

Run from this folder:  python3 derive.py   (numpy only; prints the fit's largest errors).
"""

import math

import numpy as np

SURFACES = {
    "dry_asphalt": (1.28, 23.99, 0.52),
    "wet_asphalt": (0.86, 33.82, 0.35),
}
FNOMIN = 4334.5393  # the default quarter car's static tyre load [N] (442 kg on level ground)
K_T = 220000.0
R_E = 0.316
PKY2 = 10.0


def mu_b(c, s):
    c1, c2, c3 = c
    s = np.minimum(np.abs(s), 1.0)
    return c1 * (1.0 - np.exp(-c2 * s)) - c3 * s


def magic(b, c, d, e, x):
    bx = b * x
    return d * np.sin(c * np.arctan(bx - e * (bx - np.arctan(bx))))


def weight(b, c, e, x):
    bx = b * x
    return np.cos(c * np.arctan(bx - e * (bx - np.arctan(bx))))


def levenberg_marquardt(residual, p0, iterations=400):
    p = np.array(p0, dtype=float)
    lam = 1e-3
    r = residual(p)
    for _ in range(iterations):
        jac = np.empty((r.size, p.size))
        for j in range(p.size):
            h = 1e-7 * max(1.0, abs(p[j]))
            q = p.copy()
            q[j] += h
            jac[:, j] = (residual(q) - r) / h
        a = jac.T @ jac
        g = jac.T @ r
        step = np.linalg.solve(a + lam * np.diag(np.diag(a)), -g)
        trial = residual(p + step)
        if trial @ trial < r @ r:
            p, r, lam = p + step, trial, lam * 0.3
        else:
            lam *= 10.0
        if np.linalg.norm(step) < 1e-12 * (1.0 + np.linalg.norm(p)):
            break
    return p, r


def fit(c):
    lam = np.linspace(0.0, 1.0, 401)
    target = mu_b(c, lam)

    def pure(p):
        cx, dx, kx, ex = p
        return magic(kx / (cx * dx), cx, dx, ex, lam) - target

    (cx, dx, kx, ex), r_pure = levenberg_marquardt(pure, [1.6, 1.2, 30.0, 0.0])
    kap, alp = np.meshgrid(np.linspace(0.01, 1.0, 100), np.linspace(0.0, 0.35, 36))
    ta = np.tan(alp)
    s = np.hypot(kap, ta)
    g_target = (mu_b(c, s) * kap / s) / mu_b(c, kap)

    def combined(p):
        rb1, rb2, rc1, re1 = p
        b = rb1 * np.cos(np.arctan(rb2 * kap))
        return (weight(b, rc1, re1, ta) - g_target).ravel()

    (rb1, rb2, rc1, re1), r_comb = levenberg_marquardt(combined, [10.0, 5.0, 1.0, 0.0])
    fx_err = np.max(np.abs(r_pure))
    g_err = np.max(np.abs(r_comb))
    peak = lam[np.argmax(target)]
    return dict(PCX1=cx, PDX1=dx, PKX1=kx, PEX1=ex, RBX1=rb1, RBX2=rb2, RCX1=rc1, REX1=re1), fx_err, g_err, peak


def write(name, c, p, fx_err, g_err):
    r0 = R_E + FNOMIN / K_T
    pky1 = -p["PKX1"] / math.sin(math.atan(1.0 / PKY2))
    lines = f"""[MDI_HEADER]
FILE_TYPE                = 'tir'
FILE_VERSION             = 3.0
FILE_FORMAT              = 'ASCII'
! : TIRE_VERSION :  MF 6.1
! : COMMENT :       iwmsim's Burckhardt-equivalent tyre, {name.replace('_', ' ')} (not a measured tyre)
! : COMMENT :       Derived by scenarios/tires/derive.py from Burckhardt's curve
! : COMMENT :       c1 = {c[0]}, c2 = {c[1]}, c3 = {c[2]} (the paper's Table 1).
! : COMMENT :       Fit: |mu_MF - mu_B| <= {fx_err:.4f} over slip 0..1;
! : COMMENT :       |G_xa - G_isotropic| <= {g_err:.4f} over kappa 0.01..1, alpha 0..0.35 rad.
! : COMMENT :       Licence: MIT OR Apache-2.0, as iwmsim (https://github.com/iwmsim).
$---------------------------------------------------------------------units
[UNITS]
LENGTH                   = 'meter'
FORCE                    = 'newton'
ANGLE                    = 'radians'
MASS                     = 'kg'
TIME                     = 'second'
$---------------------------------------------------------------------model
[MODEL]
FITTYP                   = 61                $Magic Formula version
TYRESIDE                 = 'LEFT'
LONGVL                   = 16.7              $Measurement speed
VXLOW                    = 1                 $Lower boundary of slip calculation
$----------------------------------------------------------------dimensions
[DIMENSION]
UNLOADED_RADIUS          = {r0:.12f}    $R_e + F_z0/k_t
$------------------------------------------------------operating conditions
[OPERATING_CONDITIONS]
INFLPRES                 = 220000            $Pressure effects are off (PPX*, PPY* = 0)
NOMPRES                  = 220000
$------------------------------------------------------------------vertical
[VERTICAL]
FNOMIN                   = {FNOMIN}         $The default quarter car's static load
VERTICAL_STIFFNESS       = {K_T:.0f}            $The paper's k_t
VERTICAL_DAMPING         = 0
FREFF                    = 1                 $R_e = R0 - F_z/k_t: the loaded radius, as the paper's R_e
$-----------------------------------------------------------------ranges
[LONG_SLIP_RANGE]
KPUMIN                   = -1
KPUMAX                   = 1
[SLIP_ANGLE_RANGE]
ALPMIN                   = -0.785398
ALPMAX                   = 0.785398
[INCLINATION_ANGLE_RANGE]
CAMMIN                   = 0
CAMMAX                   = 0
[VERTICAL_FORCE_RANGE]
FZMIN                    = 100
FZMAX                    = 13000
$---------------------------------------------------------------scaling
[SCALING_COEFFICIENTS]
LFZO                     = 1
LMUX                     = 1
LMUY                     = 1
$----------------------------------------------------------longitudinal
[LONGITUDINAL_COEFFICIENTS]
PCX1                     = {p['PCX1']:.8f}
PDX1                     = {p['PDX1']:.8f}
PDX2                     = 0                 $Burckhardt's friction does not fall with load
PEX1                     = {p['PEX1']:.8f}
PKX1                     = {p['PKX1']:.8f}
PKX2                     = 0
PKX3                     = 0
RBX1                     = {p['RBX1']:.8f}
RBX2                     = {p['RBX2']:.8f}
RCX1                     = {p['RCX1']:.8f}
REX1                     = {p['REX1']:.8f}
$---------------------------------------------------------------lateral
[LATERAL_COEFFICIENTS]
PCY1                     = {p['PCX1']:.8f}
PDY1                     = {p['PDX1']:.8f}
PEY1                     = {p['PEX1']:.8f}
PKY1                     = {pky1:.8f}     $K_ya = PKX1 F_z0 at the nominal load
PKY2                     = {PKY2}
PKY4                     = 1
RBY1                     = {p['RBX1']:.8f}
RBY2                     = {p['RBX2']:.8f}
RCY1                     = {p['RCX1']:.8f}
REY1                     = {p['REX1']:.8f}
$------------------------------------------------------------rolling
[ROLLING_COEFFICIENTS]
QSY1                     = 0.013             $iwmsim's f_r
QSY7                     = 1
$-----------------------------------------------------------aligning
[ALIGNING_COEFFICIENTS]
$ Burckhardt's model has no aligning moment: every coefficient is left at 0.
"""
    with open(f"burckhardt-{name.replace('_', '-')}.tir", "w") as f:
        f.write(lines)


if __name__ == "__main__":
    for name, c in SURFACES.items():
        p, fx_err, g_err, peak = fit(c)
        write(name, c, p, fx_err, g_err)
        print(f"{name}: {p}; max |mu error| {fx_err:.5f}, max |G error| {g_err:.5f}, Burckhardt peak slip {peak:.4f}")
