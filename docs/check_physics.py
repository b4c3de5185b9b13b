#!/usr/bin/env python3
"""Numerical checks of the equations in docs/physics.md (standard library only).

Run: python3 docs/check_physics.py
Each check prints the section of physics.md it belongs to, the value found and the value
expected; the script exits with status 1 if any check fails. Nothing here calls paramass: the
checks are independent re-computations of what the document states.
"""

import math
import sys

FAILURES = []


def check(section, what, got, want, rtol=1e-6, atol=0.0):
    ok = abs(got - want) <= atol + rtol * abs(want)
    print(f"{'ok  ' if ok else 'FAIL'} [{section}] {what}: {got:.10g} (expected {want:.10g})")
    if not ok:
        FAILURES.append((section, what))


def check_true(section, what, cond):
    print(f"{'ok  ' if cond else 'FAIL'} [{section}] {what}")
    if not cond:
        FAILURES.append((section, what))


# ---------------------------------------------------------------- section 1: the 6x6 matrix


def matmul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(len(b))) for j in range(len(b[0]))]
            for i in range(len(a))]


def transpose(a):
    return [list(r) for r in zip(*a)]


def transfer(m, r):
    """M_P = T^T M_O T with T = [[I, [r]x], [0, I]], r = P - O."""
    x, y, z = r
    skew = [[0, -z, y], [z, 0, -x], [-y, x, 0]]
    t = [[1.0 if i == j else 0.0 for j in range(6)] for i in range(6)]
    for i in range(3):
        for j in range(3):
            t[i][3 + j] = skew[i][j]
    return matmul(matmul(transpose(t), m), t)


def diag(d):
    return [[d[i] if i == j else 0.0 for j in range(6)] for i in range(6)]


def section1():
    m, d = 2.5, 0.4
    a = transfer(diag([m, m, m, 0, 0, 0]), (0, 0, d))
    check("1", "sphere moved by (0,0,d): lambda44 = m d^2", a[3][3], m * d * d)
    check("1", "sphere moved by (0,0,d): lambda55 = m d^2", a[4][4], m * d * d)
    check("1", "sphere moved by (0,0,d): lambda15 = -m d", a[0][4], -m * d)
    check("1", "sphere moved by (0,0,d): lambda24 = +m d", a[1][3], m * d)
    # Body of revolution about x, moved along its axis by s: lambda26 = -lambda35 = -l22 s,
    # lambda55 = lambda66 = l55 + l22 s^2.
    l11, l22, l55, s = 1.3, 0.7, 0.2, 0.9
    b = transfer(diag([l11, l22, l22, 0, l55, l55]), (s, 0, 0))
    check("1", "revolution body shifted along axis: lambda26 = -l22 s", b[1][5], -l22 * s)
    check("1", "revolution body shifted along axis: lambda35 = +l22 s", b[2][4], l22 * s)
    check("1", "revolution body shifted along axis: lambda55 = l55 + l22 s^2", b[4][4],
          l55 + l22 * s * s)
    check("1", "revolution body shifted along axis: lambda44 stays 0", b[3][3], 0.0, atol=1e-15)


# ------------------------------------------------------- section 3: potential-flow oracles


def ellipsoid_alphas(a1, a2, a3, n=4000, lo=-60.0, hi=60.0):
    """alpha_i = a1 a2 a3 int_0^inf dl / ((a_i^2 + l) Delta), by l = exp(x), trapezoid."""
    out = []
    for ai in (a1, a2, a3):
        h = (hi - lo) / n
        s = 0.0
        for k in range(n + 1):
            x = lo + k * h
            lam = math.exp(x)
            delta = math.sqrt((a1 * a1 + lam) * (a2 * a2 + lam) * (a3 * a3 + lam))
            f = lam / ((ai * ai + lam) * delta)
            s += f * (0.5 if k in (0, n) else 1.0)
        out.append(a1 * a2 * a3 * s * h)
    return out


def section3():
    al = ellipsoid_alphas(1.0, 1.0, 1.0)
    check("3", "sphere: alpha = 2/3", al[0], 2.0 / 3.0, rtol=1e-9)
    k = al[0] / (2 - al[0])
    check("3", "sphere: k = 1/2 (added mass = half the displaced mass)", k, 0.5, rtol=1e-9)
    check("3", "alpha1 + alpha2 + alpha3 = 2 (any ellipsoid)", sum(ellipsoid_alphas(3.0, 1.2, 0.5)),
          2.0, rtol=1e-9)
    # Prolate spheroid a/b = 2.
    a, b = 2.0, 1.0
    e = math.sqrt(1 - b * b / (a * a))
    lnq = math.log((1 + e) / (1 - e))
    alpha0 = 2 * (1 - e * e) / e ** 3 * (0.5 * lnq - e)
    beta0 = 1 / (e * e) - (1 - e * e) / (2 * e ** 3) * lnq
    al = ellipsoid_alphas(a, b, b)
    check("3", "prolate 2:1, closed-form alpha0 = quadrature", alpha0, al[0], rtol=1e-8)
    check("3", "prolate 2:1, closed-form beta0 = quadrature", beta0, al[1], rtol=1e-8)
    # The earlier notes' values are rounded to 5 decimals: k1 = 0.2100150, k2 = 0.7042104.
    check("3", "prolate 2:1, k1 = 0.21002 (5 decimals)", alpha0 / (2 - alpha0), 0.21002, atol=5e-6)
    check("3", "prolate 2:1, k2 = 0.70421 (5 decimals)", beta0 / (2 - beta0), 0.70421, atol=5e-6)
    # Thin disk as the limit of an oblate ellipsoid (thin axis 1).
    t, r = 1e-5, 1.0
    al = ellipsoid_alphas(t, r, r, n=8000, lo=-80.0, hi=60.0)
    vol = 4.0 / 3.0 * math.pi * t * r * r
    check("3", "disk broadside: k1 V -> (8/3) a^3", al[0] / (2 - al[0]) * vol, 8.0 / 3.0, rtol=1e-4)
    # Rotation about axis 2 (a diameter): Lamb art. 373 with axes (3, 1).
    aj, ak, alj, alk = r, t, al[2], al[0]
    rot = vol / 5 * (aj * aj - ak * ak) ** 2 * (alk - alj) / (
        2 * (aj * aj - ak * ak) + (aj * aj + ak * ak) * (alj - alk))
    check("3", "disk rotation about a diameter -> (16/45) a^5", rot, 16.0 / 45.0, rtol=1e-4)
    # Broadside disk from its potential jump mu = -(4/pi) sqrt(a^2 - r^2) (Lamb art. 108):
    # lambda = -rho int mu dS = (8/3) rho a^3.
    n = 200000
    s = 0.0
    for i in range(n):
        rr = (i + 0.5) / n
        s += -(4 / math.pi) * math.sqrt(1 - rr * rr) * 2 * math.pi * rr / n
    check("3", "disk from the doublet jump: -int mu dS = 8/3", -s, 8.0 / 3.0, rtol=1e-6)
    # Sphere from the surface potential phi = -(a/2) cos(theta): -int phi n_x dS = (2/3) pi a^3.
    n = 100000
    s = 0.0
    for i in range(n):
        th = (i + 0.5) * math.pi / n
        s += -(-0.5 * math.cos(th)) * math.cos(th) * 2 * math.pi * math.sin(th) * math.pi / n
    check("3", "sphere from its surface potential: (2/3) pi a^3", s, 2 * math.pi / 3, rtol=1e-8)
    # Spherical bowl, the numerically identified closed form (unverified, see physics.md 3):
    # lambda11 / (rho a^3) = (6 al - 3 sin 2al + 4 sin^3 al) / 3; limits disk and full sphere.
    bowl = lambda x: (6 * x - 3 * math.sin(2 * x) + 4 * math.sin(x) ** 3) / 3
    check("3", "bowl form at pi/2 = pi + 4/3", bowl(math.pi / 2), math.pi + 4 / 3, rtol=1e-14)
    check("3", "bowl form at pi = 2 pi (exterior + interior sphere)", bowl(math.pi), 2 * math.pi,
          rtol=1e-12)
    x = 1e-3
    check("3", "bowl form for a shallow cap -> (8/3)(a alpha)^3", bowl(x), 8 / 3 * x ** 3, rtol=1e-5)


# ---------------------------------------------------------------- section 8: US76 (needed early)

G0, R_AIR, GAMMA, R0 = 9.80665, 287.0531, 1.4, 6356766.0
LAYERS = [(0.0, 288.15, -0.0065), (11000.0, 216.65, 0.0), (20000.0, 216.65, 0.0010),
          (32000.0, 228.65, 0.0028), (47000.0, 270.65, 0.0), (51000.0, 270.65, -0.0028),
          (71000.0, 214.65, -0.0020)]


def us76(z):
    """Density, temperature (molecular-scale) and pressure below 80 km, geometric z."""
    h = R0 * z / (R0 + z)
    p = 101325.0
    for i, (hb, tb, lb) in enumerate(LAYERS):
        htop = LAYERS[i + 1][0] if i + 1 < len(LAYERS) else 84852.0
        hh = min(h, htop)
        if lb == 0.0:
            pp = p * math.exp(-G0 * (hh - hb) / (R_AIR * tb))
        else:
            pp = p * (tb / (tb + lb * (hh - hb))) ** (G0 / (R_AIR * lb))
        if h <= htop:
            t = tb + lb * (h - hb)
            return pp / (R_AIR * t), t, pp
        p = pp
    raise ValueError("above 84852 m'")


def section8():
    check("8", "US76 density at 0 m", us76(0.0)[0], 1.2250, rtol=1e-4)
    check("8", "US76 density at 11 000 m", us76(11000.0)[0], 0.36480, rtol=1e-4)
    check("8", "US76 density at 20 000 m", us76(20000.0)[0], 0.088910, rtol=1e-4)
    check("8", "geopotential of 86 km geometric = 84 852 m'", R0 * 86000 / (R0 + 86000), 84852.0,
          atol=1.0)
    # Gradient: d rho/dz = -rho (g0/(R T) + L/T) (dH/dz).
    z, dz = 1800.0, 0.5
    rho, t, _ = us76(z)
    grad = -rho * (G0 / (R_AIR * t) - 0.0065 / t) * (R0 / (R0 + z)) ** 2
    fd = (us76(z + dz)[0] - us76(z - dz)[0]) / (2 * dz)
    check("8", "US76 d rho/dz at 1800 m, analytic vs central difference", grad, fd, rtol=1e-7)


def mars(h):
    t_c = -31.0 - 0.000998 * h if h <= 7000.0 else -23.4 - 0.00222 * h
    t = t_c + 273.1
    p = 0.699 * math.exp(-0.00009 * h)
    return p / (0.1921 * t), t, p


def section8_1():
    rho, t, p = mars(0.0)
    check("8.1", "Mars datum: T = 242.1 K", t, 242.1, rtol=1e-12)
    check("8.1", "Mars datum: rho = 0.699 / (0.1921 x 242.1)", rho, 0.01502986, rtol=1e-6)
    below, above = mars(7000.0), mars(7000.0 + 1e-9)
    check("8.1", "Mars 7000 m: temperature step (K)", above[1] - below[1], -0.954, rtol=1e-9)
    check("8.1", "Mars 7000 m: density ratio above/below", above[0] / below[0], 235.114 / 234.160,
          rtol=1e-9)
    check("8.1", "Mars speed of sound at the datum, sqrt(1.33 x 191.8 x T)",
          math.sqrt(1.33 * 191.8 * t), 248.512, rtol=1e-5)
    check("8.1", "Mars R = 8314.46 / 43.34", 8314.46 / 43.34, 191.8, rtol=3e-4)
    # Log-linear table interpolation is exact for an isothermal atmosphere.
    hs = 7000.0
    f = lambda z: 1.2 * math.exp(-z / hs)
    z0, z1, z = 1000.0, 4000.0, 2345.0
    s = math.log(f(z1) / f(z0)) / (z1 - z0)
    check("8.1", "log-linear density exact for rho0 exp(-z/H)", f(z0) * math.exp(s * (z - z0)),
          f(z), rtol=1e-13)


# ---------------------------------------------------- sections 4 and 5: the paper's methods


def section4_5():
    # 4.2: the bracket 1.058 - (T - 1.31)^2 / 1.62.
    root = 1.31 - math.sqrt(1.058 * 1.62)
    check("4.2", "bracket zero at T* = 1.31 - sqrt(1.058 x 1.62)", root, 0.000817, rtol=2e-3)
    slope = -2 * (root - 1.31) / 1.62
    check("4.2", "bracket slope at its zero (= 2 sqrt(1.058/1.62))", slope, 2 * math.sqrt(1.058 / 1.62),
          rtol=1e-12)
    check("4.2", "slope ~ 1.62", slope, 1.616, rtol=1e-3)
    br = lambda x: 1.058 - (x - 1.31) ** 2 / 1.62
    check("4.2", "M_in(T*=0.01) / M_in(T*=1) below 2 %", br(0.01) / br(1.0), 0.01481, rtol=1e-3)
    check("4.2", "2/(3 pi^2) = (2 pi / 3)(1/pi)^3", 2 / (3 * math.pi ** 2), 2 * math.pi / 3 / math.pi ** 3,
          rtol=1e-14)
    # Section 5: the paper's drogue.
    s0, cds, mc, mp, z, v = 0.35, 0.1225, 0.17, 14.0, 1800.0, 400.0
    d0 = math.sqrt(4 * s0 / math.pi)
    check("5", "D0 = sqrt(4 S0 / pi)", d0, 0.6676, rtol=1e-4)
    rho, t, _ = us76(z)
    check("5", "US76 density at 1800 m", rho, 1.0269, rtol=1e-4)
    a = math.sqrt(GAMMA * R_AIR * t)
    check("5", "speed of sound at 1800 m", a, 333.3, rtol=2e-4)
    check("5", "Mach number", v / a, 1.20, rtol=3e-3)
    q = 0.5 * rho * v * v
    check("5", "q", q, 82150.0, rtol=1e-4)
    check("5", "q CdS", q * cds, 10060.0, rtol=1e-3)
    check("5", "1.05 q CdS", 1.05 * q * cds, 10570.0, rtol=1e-3)
    m = mc + mp
    rm = rho * cds ** 1.5 / m
    check("5", "mass ratio R_m", rm, 0.0031, rtol=2e-2)
    tf = 14 * d0 / v
    check("5", "t_f = 14 D0 / V", tf, 0.02336, rtol=1e-3)
    # 4.3 with the inferred coefficients.
    rcp = 0.70 * d0 / 2
    vin = 2 * math.pi * rcp ** 3 / 3
    check("4.3/5", "radial M_Ar = rho 0.900 V_in", rho * 0.900 * vin, 0.0247, rtol=2e-3)
    check("4.3/5", "axial M_Ax = rho 1.144 V_in", rho * 1.144 * vin, 0.0314, rtol=2e-3)
    check("4.4", "lambda55 = rho pi R^5 / 6 = rho V_in R^2 / 4", rho * math.pi * rcp ** 5 / 6,
          rho * vin * rcp ** 2 / 4, rtol=1e-14)
    vs = math.sqrt(2 * m * G0 / (rho * cds))
    check("4.3/5", "N_h = (V_i / V_e)^2 of the example", (v / vs) ** 2, 72.4, rtol=2e-3)
    im = 2 * rho * d0 ** 3 / (3 * math.pi ** 2) * br(1.0) + rho * d0 ** 3 / (4 * math.pi ** 2)
    check("4.2/5", "internal-mass method at T* = 1", im, 0.02835, rtol=1e-3)
    # The paper's eq. 2 with dV/dt = 0, dM_A/dt = M_A / t_f.
    ma = rho * 1.144 * vin
    eq2 = q * cds + v * ma / tf + mp * G0 * math.sin(math.radians(81))
    check("2/5", "eq. 2 as the paper uses it", eq2, 10737.0, rtol=1e-3)
    # Pflanz on the example.
    a_b = 2 * m / (rho * cds * v * tf)
    check("6/5", "ballistic parameter A", a_b, 24.1, rtol=3e-3)
    check("6", "R_m A = sqrt(pi CD0) / n", rm * a_b, math.sqrt(math.pi * cds / s0) / 14, rtol=1e-12)


# ---------------------------------------------------------------- section 6: opening loads


def pflanz_closed(a, j):
    tau_m = (j * (j + 1) * a / (j + 2)) ** (1 / (j + 1))
    if tau_m <= 1:
        return ((j + 2) / (2 * (j + 1))) ** 2 * tau_m ** j, tau_m
    return (1 + 1 / ((j + 1) * a)) ** -2, 1.0


def integrate_opening(a, j, g_par=0.0, sin_g=1.0, tau_end=1.0, n=20000):
    """dv/dtau = G sin(gamma) - v^2 r(tau) / A, r = min(tau, 1)^j, straight path, RK4.

    Returns the peak of the force ratio r v^2 and where it is. j < 1 has an unbounded dr/dtau at
    0 but r itself is bounded, so RK4 on v is fine.
    """
    r = lambda x: min(x, 1.0) ** j
    f = lambda x, v: g_par * sin_g - v * v * r(x) / a
    h = tau_end / n
    x, v = 0.0, 1.0
    best = (0.0, 0.0)
    for _ in range(n):
        k1 = f(x, v)
        k2 = f(x + h / 2, v + h * k1 / 2)
        k3 = f(x + h / 2, v + h * k2 / 2)
        k4 = f(x + h, v + h * k3)
        v += h * (k1 + 2 * k2 + 2 * k3 + k4) / 6
        x += h
        load = r(x) * v * v
        if load > best[0]:
            best = (load, x)
    return best


def section6():
    for j in (0.5, 1.0, 2.0):
        for a in (0.1, 1.0, 10.0):
            x1, tau = pflanz_closed(a, j)
            num, tau_num = integrate_opening(a, j)
            check("6", f"Pflanz X1 closed form vs RK4, j={j}, A={a}", x1, num, rtol=1e-5)
            check("6", f"Pflanz tau_m closed form vs RK4, j={j}, A={a}", tau, tau_num, atol=2e-3)
    # X1 > 0.9 needs A above 12.3 (j = 1/2), 9.24 (j = 1), 6.16 (j = 2) when the peak is at t_f.
    for j, want in ((0.5, 12.3), (1.0, 9.24), (2.0, 6.16)):
        a_lim = 1 / ((j + 1) * (0.9 ** -0.5 - 1))
        check("6", f"A for X1 = 0.9, j={j}", a_lim, want, rtol=2e-3)
    # Snatch: energy 1/2 mu dV^2 = 1/2 k x^2, T = k x.
    dv, k, m1, m2 = 10.0, 5e4, 1.0, 4.0
    mu = m1 * m2 / (m1 + m2)
    check("6.7", "snatch T = dV sqrt(k mu)", k * math.sqrt(mu / k) * dv, dv * math.sqrt(k * mu),
          rtol=1e-14)
    # 6.8: G A = (V_e / V_s)^2.
    m, g, rho, cds, vs, tf = 20.5, 9.80665, 1.17, 5.48, 25.0, 0.96
    a_b = 2 * m / (rho * cds * vs * tf)
    ve2 = 2 * m * g / (rho * cds)
    check("6.8", "G A = (V_e / V_s)^2", (g * tf / vs) * a_b, ve2 / vs ** 2, rtol=1e-12)
    # 6.8: with gravity the load rises after full open iff v(1)^2 < G A sin(gamma).
    for (a, j, gp) in ((5.0, 1.0, 0.3), (20.0, 1.0, 0.3), (40.0, 2.0, 0.05), (2.0, 2.0, 0.3)):
        peak, tau_peak = integrate_opening(a, j, g_par=gp, tau_end=6.0, n=60000)
        v1 = speed_at_one(a, j, gp)
        after = tau_peak > 1.0 + 1e-3
        check_true("6.8", f"A={a}, j={j}, G={gp}: peak after full open ({after}, tau={tau_peak:.3f}) "
                   f"iff v(1)^2 = {v1 * v1:.3f} < G A = {gp * a:.3f}", after == (v1 * v1 < gp * a))


def speed_at_one(a, j, gp, n=20000):
    f = lambda x, v: gp - v * v * x ** j / a
    h = 1.0 / n
    x, v = 0.0, 1.0
    for _ in range(n):
        k1 = f(x, v)
        k2 = f(x + h / 2, v + h * k1 / 2)
        k3 = f(x + h / 2, v + h * k2 / 2)
        k4 = f(x + h, v + h * k3)
        v += h * (k1 + 2 * k2 + 2 * k3 + k4) / 6
        x += h
    return v


def normal_upper_tail_nr(z):
    """The Chebyshev erfc fit the code uses (Numerical Recipes 3rd ed. 6.2)."""
    x = z / math.sqrt(2)
    t = 1 / (1 + 0.5 * abs(x))
    c = [-1.26551223, 1.00002368, 0.37409196, 0.09678418, -0.18628806, 0.27886807,
         -1.13520398, 1.48851587, -0.82215223, 0.17087277]
    poly = c[-1]
    for ci in reversed(c[1:-1]):
        poly = ci + t * poly
    poly = -x * x + c[0] + t * poly
    erfc = t * math.exp(poly)
    return 0.5 * (erfc if x >= 0 else 2 - erfc)


def section6_9():
    for z in (0.5, 2.0, 3.09, 4.0):
        check("6.9", f"P(Z > {z}), fit vs math.erfc", normal_upper_tail_nr(z),
              0.5 * math.erfc(z / math.sqrt(2)), rtol=2e-7)
    check("6.9", "sigma for 1e-3 outside one bound is nominal distance / 3.09",
          0.5 * math.erfc(3.0902 / math.sqrt(2)), 1e-3, rtol=1e-3)


# ------------------------------------------------------------- section 7: equations of motion


def power_exponent(mfun, p1=1e-8, p2=1e-5, h=1e-3):
    """The code's measurement: e = ln(rate(p2)/rate(p1)) / ln(p2/p1), rates by differences."""
    rate = lambda x: (mfun(x * (1 + h)) - mfun(x * (1 - h))) / (2 * h * x)
    return math.log(rate(p2) / rate(p1)) / math.log(p2 / p1)


def section7_2():
    for j in (0.3, 0.5, 0.6, 0.8):
        ratio = lambda tau, r0=0.0: r0 + (1 - r0) * tau ** j
        # drag area: M ~ r^1.5; filling radius (axial): M ~ R_c^4 ~ r^2; both from r0 = 0.
        e_da = power_exponent(lambda x: ratio(x) ** 1.5)
        e_fr = power_exponent(lambda x: ratio(x) ** 2)
        check("7.2", f"drag-area rate exponent from zero area, j={j}: 1.5 j - 1", e_da, 1.5 * j - 1,
              atol=1e-6)
        check("7.2", f"filling-radius rate exponent from zero area, j={j}: 2 j - 1", e_fr, 2 * j - 1,
              atol=1e-6)
        # From a non-zero ratio (disreef, initial area): j - 1 for every smooth M(r). With
        # M ~ r^1.5 the rate is ~ r^0.5 tau^(j-1); measured between the code's probes 1e-8 and
        # 1e-5 the r^0.5 factor adds 0.5 ln(r(1e-5)/r(1e-8)) / ln(1000), which -> 0 with r0 > 0.
        e_re = power_exponent(lambda x: ratio(x, 0.1) ** 1.5)
        shift = 0.5 * math.log(ratio(1e-5, 0.1) / ratio(1e-8, 0.1)) / math.log(1e3)
        check("7.2", f"rate exponent from r0 = 0.1, j={j}: j - 1 (+ probe shift {shift:.4f})", e_re,
              j - 1 + shift, atol=1e-5)
    # The code's measured value on a UAV deck: -0.24999999775 for drag-area, j = 0.5.
    check("7.2", "code's measured rate_exponent (drag-area, j = 0.5) vs 1.5 j - 1", -0.24999999775,
          -0.25, atol=1e-8)
    # Impulse of V dM_A over [0, eps] is ~ V M_A(eps) -> 0, although dM_A/dt is unbounded.
    j, v = 0.5, 25.0
    mfun = lambda t: 10.0 * t ** (1.5 * j)
    for eps in (1e-2, 1e-4, 1e-6):
        n = 200000
        # Stieltjes sum of V dM on a geometric grid (exact for constant V).
        s = sum(v * (mfun(eps * (k + 1) / n) - mfun(eps * k / n)) for k in range(n))
        check("7.2", f"impulse of V dM_A over [0, {eps}] = V M_A(eps)", s, v * mfun(eps), rtol=1e-9)
    # The momentum variable P = (m + M) V obeys a regular equation dP/dt = F(P/(m+M)); the
    # integrated first step P1 = P0 + F0 eps has error O(eps^2).
    m, k = 20.0, 0.8
    mfun = lambda t: 10.0 * t ** 0.75
    f = lambda t, p: -k * (p / (m + mfun(t))) ** 2
    p0 = m * 25.0

    def ref(eps, n=20000):
        h, t, p = eps / n, 0.0, p0
        for _ in range(n):
            k1 = f(t, p)
            k2 = f(t + h / 2, p + h * k1 / 2)
            k3 = f(t + h / 2, p + h * k2 / 2)
            k4 = f(t + h, p + h * k3)
            p += h * (k1 + 2 * k2 + 2 * k3 + k4) / 6
            t += h
        return p

    errs = []
    for eps in (1e-2, 1e-3):
        errs.append(abs(p0 + f(0.0, p0) * eps - ref(eps)))
    order = math.log(errs[0] / errs[1]) / math.log(10.0)
    check_true("7.2", f"integrated first step: error order {order:.2f} >= 1.7 (O(eps^2) up to the "
               "tau^0.75 term of M in F)", order >= 1.7)


def section7_3():
    # Tangential and normal components of the frame force -m wdot e_x and of gravity, with
    # e_t = (cos g, -sin g), e_n = d e_t / d g = (-sin g, -cos g) in (x, h).
    gam, m, g, wdot = math.radians(35.0), 12.0, 9.80665, -0.7
    et = (math.cos(gam), -math.sin(gam))
    en = (-math.sin(gam), -math.cos(gam))
    force = (-m * wdot, -m * g)
    ft = force[0] * et[0] + force[1] * et[1]
    fn = force[0] * en[0] + force[1] * en[1]
    check("7.3", "tangential: m g sin(g) - m wdot cos(g)", ft, m * g * math.sin(gam) - m * wdot * math.cos(gam),
          rtol=1e-14)
    check("7.3", "normal: m g cos(g) + m wdot sin(g)", fn, m * g * math.cos(gam) + m * wdot * math.sin(gam),
          rtol=1e-14)
    # Without added mass the air-relative equations with the frame force reproduce the
    # ground-frame motion exactly: integrate both and compare.
    wgrad = 0.02  # dw/dh, 1/s; w = w0 + wgrad h
    w0, cd = 3.0, 0.05  # drag coefficient per unit mass (D/m = cd V^2)

    def ground(state):
        x, h, vx, vh = state
        ux, uh = vx - (w0 + wgrad * h), vh
        sp = math.hypot(ux, uh)
        return (vx, vh, -cd * sp * ux, -g - cd * sp * uh)

    def relative(state):
        v, gm, x, h = state
        wd = wgrad * (-v * math.sin(gm))
        dv = g * math.sin(gm) - cd * v * v - wd * math.cos(gm)
        dg = (g * math.cos(gm) + wd * math.sin(gm)) / v
        return (dv, dg, v * math.cos(gm) + w0 + wgrad * h, -v * math.sin(gm))

    def rk4(fun, y, h, n):
        for _ in range(n):
            k1 = fun(y)
            k2 = fun(tuple(a + h / 2 * b for a, b in zip(y, k1)))
            k3 = fun(tuple(a + h / 2 * b for a, b in zip(y, k2)))
            k4 = fun(tuple(a + h * b for a, b in zip(y, k3)))
            y = tuple(a + h / 6 * (b + 2 * c + 2 * d + e) for a, b, c, d, e in zip(y, k1, k2, k3, k4))
        return y

    v0, g0_ = 30.0, math.radians(20.0)
    h0 = 500.0
    yg = (0.0, h0, v0 * math.cos(g0_) + w0 + wgrad * h0, -v0 * math.sin(g0_))
    yr = (v0, g0_, 0.0, h0)
    yg = rk4(ground, yg, 1e-3, 5000)
    yr = rk4(relative, yr, 1e-3, 5000)
    check("7.3", "no added mass: relative-frame x equals ground-frame x after 5 s", yr[2], yg[0], rtol=1e-9)
    check("7.3", "no added mass: relative-frame h equals ground-frame h after 5 s", yr[3], yg[1], rtol=1e-9)
    # Riser load with wind: payload balance vs canopy-side balance (single body, M_A const).
    mv, mpc, ma, d, dp, vv = 20.0, 0.5, 3.0, 400.0, 10.0, 25.0
    dv = ((mv + mpc) * g * math.sin(gam) - d - dp - (mv + mpc) * wdot * math.cos(gam)) / (mv + mpc + ma)
    t_payload = mv * (g * math.sin(gam) - dv - wdot * math.cos(gam)) - dp
    t_canopy = d + (mpc + ma) * dv - mpc * g * math.sin(gam) + mpc * wdot * math.cos(gam)
    check("7.3", "riser load from the payload side = from the canopy side", t_payload, t_canopy, rtol=1e-12)
    # Steady shear w(h) e_x, vorticity (0, w', 0) in (x, y, h). Weak-shear force on a sphere
    # (Auton, Hunt & Prud'homme 1988, C_M = C_L): with Du/Dt = 0 in the ground frame,
    # (m + M) dv/dt = F - M (v - u) x omega (M = C_L rho Vol = C_M rho Vol). In air-relative
    # variables, dv/dt = du/dt + wdot e_x, wdot = w' u_h. The difference from the code's
    # (m + M) du/dt = F - m wdot e_x must be -M w' u_x e_h (vertical only).
    big_m, wp = 3.0, 0.02
    ux, uh = 20.0, -9.0
    wd = wp * uh
    cross = (-uh * wp, 0.0, ux * wp)          # u_rel x omega
    lift = (-big_m * cross[0], -big_m * cross[2])  # (x, h) components of -M u_rel x omega
    auton = (lift[0] - (m + big_m) * wd, lift[1])  # extra terms on the right of (m+M) du/dt = F
    code = (-m * wd, 0.0)
    check("7.3", "weak-shear sphere minus code, x component = 0", auton[0] - code[0], 0.0, atol=1e-12)
    check("7.3", "weak-shear sphere minus code, h component = -M w' u_x", auton[1] - code[1],
          -big_m * wp * ux, rtol=1e-12)


def main():
    section1()
    section3()
    section4_5()
    section6()
    section6_9()
    section7_2()
    section7_3()
    section8()
    section8_1()
    print()
    if FAILURES:
        print(f"{len(FAILURES)} check(s) failed")
        sys.exit(1)
    print("all checks passed")


if __name__ == "__main__":
    main()
