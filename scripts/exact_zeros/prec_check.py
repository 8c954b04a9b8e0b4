"""Checks the working precision of beam.py's rule dps_for: each function evaluated again with
150 more digits at lambda (or k) from 3 to 8017, printing the relative differences.
usage: python3 prec_check.py ARM"""
import mpmath as mp
import sys
from beam import *
import arms
a = arms.ARMS[sys.argv[1]]
xi = a.eta / a.L
for x in ['3.3', '100.7', '1464.3', '4629.1', '8017.2']:
    out = []
    for extra in [0, 150]:
        mp.mp.dps = dps_for(float(x), 'im', xi) + extra; a.setup()
        X = mp.mpf(x)
        Z, D, P = funcs(a, X)
        mp.mp.dps = dps_for(float(x), 're', xi) + extra; a.setup()
        r = zero_re_fn(a, X, True)
        out.append((Z, P, r))
    (Z0, P0, r0), (Z1, P1, r1) = out
    print(x, mp.nstr(abs(Z0/Z1-1), 3), mp.nstr(abs(P0/P1-1), 3), mp.nstr(abs(r0/r1-1), 3), 'im/re of phi_re:', mp.nstr(abs(mp.im(r1)/mp.re(r1)), 3))
