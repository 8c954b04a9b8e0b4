"""The arms of the f64-range check: the paper's benchmark at eta = 0.9 ft, 1.8 ft and the tip,
and one with EI x4, payload mass x10 and a payload inertia (Arm(L, rhoA, EI, M_L, J_L, I0, eta))."""
from beam import Arm, BENCH
ARMS = {
    'bench': BENCH,
}
ARMS['heavy'] = Arm(4.0, 0.005156777078222824, 115.00941338409132, 0.0248528043101714, 0.01, 1.0, 0.9)
ARMS['bench_eta1p8'] = Arm(4.0, 0.005156777078222824, 28.75235334602283, 0.00248528043101714, 0.0, 1.0, 1.8)
ARMS['bench_tip'] = Arm(4.0, 0.005156777078222824, 28.75235334602283, 0.00248528043101714, 0.0, 1.0, 4.0)
