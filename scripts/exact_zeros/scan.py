"""Scan + Illinois refinement of the characteristic functions in mpmath.
usage: python3 scan.py ARM(bench|heavy|...) AXIS(im|re) WMAX STEP OUT.json [START]"""
import sys, json, time
import mpmath as mp
from beam import *
import arms

def sgn(v):
    return 0 if v == 0 else (1 if v > 0 else -1)

def refine(f, a, b, fa, fb, rtol=mp.mpf('1e-22')):
    # Illinois (modified regula falsi), bracket kept
    side = 0
    for it in range(200):
        c = (a * fb - b * fa) / (fb - fa)
        fc = f(c)
        if fc == 0:
            return c
        if sgn(fc) == sgn(fb):
            b, fb = c, fc
            if side == -1: fa /= 2
            side = -1
        else:
            a, fa = c, fc
            if side == 1: fb /= 2
            side = 1
        if abs(b - a) < rtol * abs(c):
            return c
    return c

def main():
    armname, axis, wmax, step, out = sys.argv[1], sys.argv[2], float(sys.argv[3]), float(sys.argv[4]), sys.argv[5]
    arm = arms.ARMS[armname]
    mp.mp.dps = 50; arm.setup()
    W0 = float(arm.W0)
    top = (wmax / W0) ** 0.5
    if axis == 'im':
        fns = {'poles': lambda l: pole_fn(arm, l), 'zeros_im': lambda l: zero_im_fn(arm, l)}
    else:
        fns = {'zeros_re': lambda k: zero_re_fn(arm, k)}
    res = {n: [] for n in fns}
    x0 = float(sys.argv[6]) if len(sys.argv) > 6 else 0.05   # optional window start (lambda or k)
    n = 0
    prev = None
    t0 = time.time()
    while True:
        x = x0 + n * step
        if x > top + step: break
        mp.mp.dps = dps_for(x + step, axis, arm.eta / arm.L); arm.setup()
        X = mp.mpf(x)
        if axis == 'im':
            Z, D, P = funcs(arm, X)
            vals = {'poles': P, 'zeros_im': Z}
        else:
            vals = {'zeros_re': zero_re_fn(arm, X)}
        if prev is not None:
            for name in fns:
                fa, fb = prev[1][name], vals[name]
                if sgn(fa) * sgn(fb) < 0:
                    r = refine(fns[name], prev[0], X, fa, fb)
                    res[name].append(mp.nstr(r, 30))
                elif fb == 0:
                    res[name].append(mp.nstr(X, 30))
        prev = (X, vals)
        n += 1
        if n % 2000 == 0:
            print(armname, axis, x, time.time() - t0, {k: len(v) for k, v in res.items()}, flush=True)
    json.dump({'arm': armname, 'axis': axis, 'W0': mp.nstr(arm.W0, 30), 'top': top, 'step': step,
               'roots_lambda': res}, open(out, 'w'), indent=0)

if __name__ == '__main__':
    main()
