from beam import Arm, BENCH
ARMS = {'bench': BENCH}
