"""NumPy's whole-array form of the frame expression benches/speed.rs times
with `calc`: f26 = f20*cos(f5 deg) - f24*sin(f5 deg), on the same inputs
(deterministic, so both sides compute the same numbers). Prints one line:
`numpy_calc_ms <median of 15> n <points>`. Only the benchmark runs it
(`pip install numpy`); the tests never need Python.

    python3 benches/numpy_calc.py 1000000
"""
import sys
import time

import numpy as np

n = int(sys.argv[1]) if len(sys.argv) > 1 else 1_000_000
i = np.arange(n, dtype=np.float64)
f5 = (i * 0.137) % 360.0 - 180.0
f20 = np.sin(i * 0.001) * 0.3
f24 = np.cos(i * 0.0007) * 0.2
k = np.pi / 180.0


def run():
    return f20 * np.cos(f5 * k) - f24 * np.sin(f5 * k)


run()
times = []
for _ in range(15):
    t0 = time.perf_counter()
    out = run()
    times.append(time.perf_counter() - t0)
times.sort()
print(f"numpy_calc_ms {times[len(times) // 2] * 1e3:.3f} n {n} check {out.sum():.12e}")
