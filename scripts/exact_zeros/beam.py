"""Independent high-precision characteristic functions of the hub-driven Euler-Bernoulli arm.

phi'''' = lam^4 phi on [0,1], lam^4 = -rhoA s^2 L^4/EI.
Basis f = (cos lam x, sin lam x, cosh lam x, sinh lam x).
Rows (linear functionals on the 4 coefficients):
  R0   : phi(0)                       (hub: u(0)=0)
  R1   : phi'(0)
  R2   : phi''(0)
  Rxi  : phi(xi)
  T1   : phi''(1) - J lam^4 phi'(1)    (tip moment, payload inertia)
  T2   : phi'''(1) + M lam^4 phi(1)    (tip shear, payload mass)
psi(x) = det[R0, ev_x, T1, T2] spans {phi(0)=0, T1=T2=0}; phi_h = psi/psi'(0).
  Delta = det[R0, R1, T1, T2]             (clamped-mass determinant)
  Z     = det[R0, Rxi, T1, T2]            (zeros of G_y:  G_y ~ Z/P)
  P     = det[R0, R2 + iota lam^4 R1, T1, T2]   (free-hub poles: tau = 0 <=> phi''(0) + iota lam^4 phi'(0) = 0)
"""
import mpmath as mp

class Arm:
    def __init__(self, L, rhoA, EI, ML, JL, I0, eta):
        self.L, self.rhoA, self.EI, self.ML, self.JL, self.I0, self.eta = L, rhoA, EI, ML, JL, I0, eta
    def setup(self):
        mpf = mp.mpf
        L, rhoA, EI = mpf(self.L), mpf(self.rhoA), mpf(self.EI)
        self.M = mpf(self.ML) / (rhoA * L)
        self.J = mpf(self.JL) / (rhoA * L**3)
        self.iota = mpf(self.I0) / (rhoA * L**3)
        self.xi = mpf(self.eta) / L
        self.W0 = mp.sqrt(EI / (rhoA * L**4))

BENCH = Arm(4.0, 0.005156777078222824, 28.75235334602283, 0.00248528043101714, 0.0, 1.0, 0.9)

def dps_for(absl, axis='im', xi=0.225):
    # cancellation loss: ~lam/ln10 = 0.434*lam digits on the imaginary axis (|Z| ~ e^lam against
    # terms ~ e^{2 lam}); on the real axis |Z| ~ e^{sqrt2 k - k xi/sqrt2} against terms
    # e^{(2+xi) k/sqrt2}: sqrt2*xi*k/ln10 = 0.614*xi*k digits (measured by prec_check.py)
    return int(60 + (0.5 if axis == 'im' else 0.65 * xi + 0.05) * float(absl))

def rows(arm, lam):
    """Return R1, R2, Rxi, T1, T2 (R0 = [1,0,1,0] handled analytically)."""
    c1, s1 = mp.cos(lam), mp.sin(lam)
    e = mp.exp(lam); ei = 1 / e
    ch1, sh1 = (e + ei) / 2, (e - ei) / 2
    l2 = lam * lam; l3 = l2 * lam; l4 = l2 * l2
    # derivatives at 1 (d/dx includes lam factors)
    f1 = [c1, s1, ch1, sh1]
    d1 = [-lam * s1, lam * c1, lam * sh1, lam * ch1]
    d2 = [-l2 * c1, -l2 * s1, l2 * ch1, l2 * sh1]
    d3 = [l3 * s1, -l3 * c1, l3 * sh1, l3 * ch1]
    T1 = [d2[j] - arm.J * l4 * d1[j] for j in range(4)]
    T2 = [d3[j] + arm.M * l4 * f1[j] for j in range(4)]
    lx = lam * arm.xi
    ex = mp.exp(lx); exi = 1 / ex
    Rxi = [mp.cos(lx), mp.sin(lx), (ex + exi) / 2, (ex - exi) / 2]
    R1 = [0, lam, 0, lam]
    R2 = [-l2, 0, l2, 0]
    return R1, R2, Rxi, T1, T2, l4

def det_with_R0(A, B, C):
    """det[[1,0,1,0],A,B,C]: col3 -= col1, expand along row 0 -> 3x3 of columns (2, 3-1, 4)."""
    a = [A[1], A[2] - A[0], A[3]]
    b = [B[1], B[2] - B[0], B[3]]
    c = [C[1], C[2] - C[0], C[3]]
    return (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0])
            + a[2] * (b[0] * c[1] - b[1] * c[0]))

def funcs(arm, lam):
    R1, R2, Rxi, T1, T2, l4 = rows(arm, lam)
    Z = det_with_R0(Rxi, T1, T2)
    D = det_with_R0(R1, T1, T2)
    Ph = [R2[j] + arm.iota * l4 * R1[j] for j in range(4)]
    P = det_with_R0(Ph, T1, T2)
    return Z, D, P

# ---- real scalar functions whose sign changes are roots -------------------------
def pole_fn(arm, lam):         # lam = sqrt(omega/W0) > 0, s = i omega
    return funcs(arm, lam)[2]

def zero_im_fn(arm, lam):
    return funcs(arm, lam)[0]

def zero_re_fn(arm, k, check=False):   # s = sigma > 0, lam = k e^{-i pi/4}, k = sqrt(sigma/W0)
    lam = k * mp.expjpi(mp.mpf(-1) / 4)
    Z, D, P = funcs(arm, lam)
    phi = Z / D                      # phi_h(xi), real
    if check:
        return phi
    return mp.re(phi)
