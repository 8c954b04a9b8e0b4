"""The fixture of crates/flexarm-analysis/tests/analysis/exact.rs's f64 range test: the poles,
imaginary-axis zeros and real-axis zeros of y(0.9 ft)/tau of the paper's benchmark arm, from the
independent 60-digit-plus evaluation of the characteristic determinants in beam.py (which does
not port the Rust numerics: it expands phi in cos, sin, cosh, sinh and takes Cramer's
determinants). Regenerate (takes tens of minutes: the precision grows with lambda):

    cd scripts/exact_zeros
    python3 scan.py bench im 3e8 0.25 bench_im.json
    python3 scan.py bench re 3e8 0.5 bench_re.json
    python3 make_fixture.py bench_im.json bench_re.json \
        ../../crates/flexarm-analysis/tests/analysis/fixtures/exact_zeros.json

It keeps lambda <= LAMBDA_MAX on the imaginary axis and k <= K_MAX on the real axis (the
library's real-axis limit at eta = 0.9 ft: k xi / sqrt(2) <= 690, xi = 0.9 / 4), as
omega = lambda^2 Omega_0 (rad/s) with 20 significant digits.
"""
import json, sys
import mpmath as mp

LAMBDA_MAX = 4400.0
K_MAX = 690 * 2 ** 0.5 / (0.9 / 4.0)

def main():
    im, re_, out = json.load(open(sys.argv[1])), json.load(open(sys.argv[2])), sys.argv[3]
    mp.mp.dps = 40
    w0 = mp.mpf(im['W0'])
    sq = lambda xs, top: [mp.nstr(mp.mpf(x) ** 2 * w0, 20) for x in xs if float(x) <= top]
    fixture = {
        'arm': 'de_luca_siciliano_1989', 'eta': 0.9, 'omega0': im['W0'],
        'lambda_max': LAMBDA_MAX, 'k_max': K_MAX,
        'poles': sq(im['roots_lambda']['poles'], LAMBDA_MAX),
        'zeros_imaginary': sq(im['roots_lambda']['zeros_im'], LAMBDA_MAX),
        'zeros_real': sq(re_['roots_lambda']['zeros_re'], K_MAX),
    }
    json.dump(fixture, open(out, 'w'), indent=0)

if __name__ == '__main__':
    main()
