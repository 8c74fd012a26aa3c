"""Writes the multi-element GMS servo data files bench/data/gms_nNNN.json.

Formula (deterministic, no randomness), for N friction elements i = 1..N:
    w_i     = 2 i / (N (N + 1))            (weights 1/N(N+1)*2, summing to 1)
    gamma_i = 1e5 * w_i                    [N/m]    (total stiffness 1e5, the paper's mono value)
    delta_i = gamma_i * sqrt(1e5) / 1e5    [N s/m]  (delta_i / gamma_i = 1/sqrt(1e5) for every i)
    r       = 2000                         the pole-disk radius of the feasible variant
Equal delta_i/gamma_i ratios avoid the SPR conflict of unequal ratios for N > 1 (which
force pi + P22 = 0); N = 1 gives the paper's Section 5 data (gamma = 1e5, delta =
sqrt(1e5)) except r.  The paper's r = 10 has no solution (docs/gms/infeasibility.md:
infeasible for every r <= 296.2 at N = 1), so the benchmark times the feasible variant
r = 2000, whose N = 1 design and controller are verified.  Every other param keeps the
spec's default.  Use: `lmi solve specs/gms_servo.lmi --data bench/data/gms_n005.json`.
"""

import json
import math
import os
import sys

SIZES = [1, 2, 5, 10, 20, 50]


def gms_data(n):
    w = [2.0 * i / (n * (n + 1)) for i in range(1, n + 1)]
    gamma = [1e5 * x for x in w]
    delta = [g * math.sqrt(1e5) / 1e5 for g in gamma]
    return {"N": n, "gamma": gamma, "delta": delta, "r": 2000.0}


def main(out_dir):
    os.makedirs(out_dir, exist_ok=True)
    for n in SIZES:
        path = os.path.join(out_dir, f"gms_n{n:03d}.json")
        text = json.dumps(gms_data(n), indent=1, sort_keys=True) + "\n"
        with open(path, "w") as f:
            f.write(text)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "data"))
