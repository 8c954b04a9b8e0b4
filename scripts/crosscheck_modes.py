#!/usr/bin/env python3
"""Independent high-precision cross-check of the clamped-mass beam eigenproblem.

Solves the 4x4 boundary-value determinant for
    phi(xi) = C1 sin(b xi) + C2 cos(b xi) + C3 sinh(b xi) + C4 cosh(b xi)
with phi(0) = phi'(0) = 0, phi''(1) = J b^4 phi'(1), phi'''(1) = -M b^4 phi(1)
in mpmath at high precision (no use of the printed frequency equation and no
code shared with flexarm), normalizes int_0^1 phi^2 = 1 with phi(1) > 0 and
prints beta, phi(1), phi'(1), int xi phi, int phi''^2.  The values are used as
reference data in crates/flexarm-modes/tests/modes/reference.rs.
"""
import sys
import mpmath as mp


def bc_matrix(b, M, J):
    s, c, sh, ch = mp.sin(b), mp.cos(b), mp.sinh(b), mp.cosh(b)
    # derivatives w.r.t. xi of the four basis functions at xi = 1 (d^k / b^k)
    f0 = [s, c, sh, ch]
    f1 = [c, -s, ch, sh]
    f2 = [-s, -c, sh, ch]
    f3 = [-c, s, ch, sh]
    rows = [
        [0, 1, 0, 1],  # phi(0)
        [1, 0, 1, 0],  # phi'(0)/b
        [b**2 * f2[k] - J * b**4 * b * f1[k] for k in range(4)],
        [b**3 * f3[k] + M * b**4 * f0[k] for k in range(4)],
    ]
    return mp.matrix(rows)


def det_scaled(b, M, J):
    return mp.det(bc_matrix(b, M, J)) / mp.cosh(b) / (1 + M * b + J * b**3 + M * J * b**4)


def roots(M, J, n, step=mp.mpf("0.01")):
    out = []
    b = mp.mpf("1e-3")
    fa = det_scaled(b, M, J)
    while len(out) < n:
        b2 = b + step
        fb = det_scaled(b2, M, J)
        if fa == 0 or fa * fb < 0:
            out.append(mp.findroot(lambda x: det_scaled(x, M, J), (b, b2), solver="anderson"))
        b, fa = b2, fb
    return out


def mode(b, M, J):
    A = bc_matrix(b, M, J)
    # null vector: fix C1 = 1 unless degenerate, solve rows 0, 1, 2
    sub = mp.matrix([[A[r, c] for c in (1, 2, 3)] for r in (0, 1, 2)])
    rhs = mp.matrix([-A[r, 0] for r in (0, 1, 2)])
    C = [mp.mpf(1)] + list(mp.lu_solve(sub, rhs))
    phi = lambda x, d=0: (
        C[0] * b**d * mp.diff(mp.sin, b * x, d) + C[1] * b**d * mp.diff(mp.cos, b * x, d)
        + C[2] * b**d * mp.diff(mp.sinh, b * x, d) + C[3] * b**d * mp.diff(mp.cosh, b * x, d)
    )
    pts = mp.linspace(0, 1, int(b) + 2)
    norm2 = mp.quad(lambda x: phi(x) ** 2, pts)
    s = 1 / mp.sqrt(norm2)
    if phi(1) < 0:
        s = -s
    tip = s * phi(1)
    slope = s * phi(1, 1)
    first_moment = s * mp.quad(lambda x: x * phi(x), pts)
    curv2 = s**2 * mp.quad(lambda x: phi(x, 2) ** 2, pts)
    curv0 = s * phi(0, 2)
    return tip, slope, first_moment, curv2, curv0


def root_near(M, J, guess, half_width=1.2, step=mp.mpf("0.02")):
    """All roots in [guess - half_width, guess + half_width] (for single high modes)."""
    out = []
    b = guess - half_width
    fa = det_scaled(b, M, J)
    while b < guess + half_width:
        b2 = b + step
        fb = det_scaled(b2, M, J)
        if fa * fb < 0:
            out.append(mp.findroot(lambda x: det_scaled(x, M, J), (b, b2), solver="anderson"))
        b, fa = b2, fb
    return out


if __name__ == "__main__":
    if sys.argv[1] == "--near":
        # --near M J GUESS: roots near GUESS, with their modal values
        M = mp.mpf(sys.argv[2]); J = mp.mpf(sys.argv[3]); g = mp.mpf(sys.argv[4])
        mp.mp.dps = 40 + int(g / 2)
        for b in root_near(M, J, g):
            tip, slope, fm, c2, c0 = mode(b, M, J)
            print(mp.nstr(b, 17), mp.nstr(tip, 17), mp.nstr(slope, 17), mp.nstr(fm, 17), mp.nstr(c2, 17), mp.nstr(c0, 17))
        sys.exit(0)
    M = mp.mpf(sys.argv[1]); J = mp.mpf(sys.argv[2]); n = int(sys.argv[3])
    which = [int(k) for k in sys.argv[4].split(",")] if len(sys.argv) > 4 else list(range(1, n + 1))
    mp.mp.dps = 40 + int(4 * n)
    rs = roots(M, J, n)
    for k in which:
        b = rs[k - 1]
        tip, slope, fm, c2, c0 = mode(b, M, J)
        print(k, mp.nstr(b, 17), mp.nstr(tip, 17), mp.nstr(slope, 17), mp.nstr(fm, 17), mp.nstr(c2, 17), mp.nstr(c0, 17))


def high_mode(M, J, guess):
    """β, φ(1), φ'(1), φ''(0) for a single high mode near `guess`, normalized with the
    identity 4β⁴∫φ² = [β⁴φ² − 2φ'φ''' + φ''² ]₁ + [3φφ''' − φ'φ'']₁ (from φ'''' = β⁴φ and the
    clamp), since adaptive quadrature at the ~β/2 digits needed here is too slow."""
    mp.mp.dps = 40 + int(guess / 2)
    out = []
    for b in root_near(M, J, mp.mpf(guess)):
        A = bc_matrix(b, M, J)
        sub = mp.matrix([[A[r, c] for c in (1, 2, 3)] for r in (0, 1, 2)])
        rhs = mp.matrix([-A[r, 0] for r in (0, 1, 2)])
        C = [mp.mpf(1)] + list(mp.lu_solve(sub, rhs))
        fs = [mp.sin, mp.cos, mp.sinh, mp.cosh]
        d = lambda x, k: sum(C[i] * b**k * mp.diff(fs[i], b * x, k) for i in range(4))
        p0, p1, p2, p3 = (d(1, k) for k in range(4))
        norm2 = (b**4 * p0**2 - 2 * p1 * p3 + p2**2 + 3 * p0 * p3 - p1 * p2) / (4 * b**4)
        s = 1 / mp.sqrt(norm2)
        if p0 < 0:
            s = -s
        out.append((b, s * p0, s * p1, s * d(0, 2)))
    return out
