"""The Watson analysis of examples/watson.rhai (and of the batch step
examples/batch_watson.rhai) written with NumPy, for the whole-process and
batch comparisons of benches/compare_watson.rs (issue 12). Only the
benchmark runs it (`pip install numpy`); the tests never need Python.

    python3 benches/compare/numpy_watson.py run TRIAL DUMP.csv
        what `magic run examples/watson.rhai --data TRIAL --dump 1-40
        --dump-csv DUMP.csv` does: reads trial.toml, phi.mg2, roti.mg2,
        rate.mg2, freq, acoeff and bcoeff, computes the sensor macro's and
        accs's frames 1-40 (macros/watson.rhai, macros/expt.rhai,
        macros/accs.rhai, step by step), prints the script's map and writes
        the 40-frame dump in the same CSV form (header `point,x,f1,…,f40`,
        points 5 to num, every number in its shortest round-trip digits laid
        out as Rust's Display writes them: `5`, not `5.0`; never an exponent).

    python3 benches/compare/numpy_watson.py batch RUNS SUMMARY.csv TRIAL...
        a warm loop (NumPy imported once) doing what `magic batch --script
        examples/batch_watson.rhai --set png=false` does for each trial: the
        arm fit (src/armfit.rs: fly-back repair, time against unwrapped angle
        by normal equations, ω = 1/G projected onto Eq. 6), the fractional
        arm delay (unwrapfr, then a cubic Lagrange shift), the sensor macro,
        accs, the rate regression, and summary.csv. Prints
        `numpy_batch_ms_per_trial <median of RUNS loops> trials <n>`.

Every step follows the engine's definition (the same stencils, the same
round half away from zero, the same upper median, the same sequential
sums where the order matters), so the values agree to rounding; they are
not bit-identical (NumPy's sin and cos are not the engine's, and the
Fourier series is evaluated harmonic by harmonic here, by the angle-addition
recurrence there).
"""
import math
import sys
import time

import numpy as np

PI = math.pi
G = 9.8062  # src/memo.rs GRAVITY_M_S2, the session constant g
DEG = PI / 180.0  # src/frames/trig.rs: sin(S * PI / 180)


def rust_round(x):
    """f64::round: half away from zero (NumPy's round is half to even)."""
    t = np.trunc(x)
    return t + np.where(np.abs(x - t) >= 0.5, np.sign(x), 0.0)


def wrap_deg_180(a):
    w = a - 360.0 * rust_round(a / 360.0)
    return np.where(w <= -180.0, w + 360.0, w)


def upper_median(v):
    return np.sort(v)[len(v) // 2]


# ---- files ------------------------------------------------------------


def read_i2(path, limit):
    return np.fromfile(path, dtype="<i2", count=limit).astype(np.float64)


def read_numbers(path):
    with open(path, "rb") as f:
        return np.array([float(w) for w in f.read().split()], dtype=np.float64)


def table_plate(trial):
    table = None
    in_spec = False
    with open(f"{trial}/trial.toml") as f:
        for line in f:
            line = line.strip()
            if line.startswith("["):
                in_spec = line == "[spec]"
            elif in_spec and "=" in line:
                key, value = (w.strip() for w in line.split("=", 1))
                if key == "table":
                    table = value.strip('"')
    return {"vert": 0, "horiz": 1}[table]


# ---- the engine's commands that are not one NumPy call ----------------


def flyback(angle):
    """dsp::flyback::repair_flybacks, as its linear scan: the worst misfit
    first (the later sample among equals), while it exceeds 2° + 10 × the
    median misfit, at most n/10 repairs."""
    a = angle.copy()
    n = len(a)

    def predicted(i):
        if i == 0:
            return a[1] - wrap_deg_180(a[2] - a[1])
        if i == n - 1:
            return a[n - 2] + wrap_deg_180(a[n - 2] - a[n - 3])
        return a[i - 1] + 0.5 * wrap_deg_180(a[i + 1] - a[i - 1])

    pred = np.empty(n)
    pred[1:-1] = a[:-2] + 0.5 * wrap_deg_180(a[2:] - a[:-2])
    pred[0] = predicted(0)
    pred[-1] = predicted(n - 1)
    misfit = np.abs(wrap_deg_180(a - pred))
    threshold = 2.0 + 10.0 * upper_median(misfit)
    repaired = []
    while len(repaired) < n // 10:
        worst = n - 1 - int(np.argmax(misfit[::-1]))
        if not misfit[worst] > threshold:
            break
        a[worst] = predicted(worst) % 360.0
        repaired.append(worst)
        for j in range(max(worst - 2, 0), min(worst + 3, n)):
            misfit[j] = abs(float(wrap_deg_180(a[j] - predicted(j))))
    return a, sorted(repaired)


def derivx(s):
    """frames::calculus::derivx: fourth-order differences, one-sided at the
    first and last two points."""
    d = np.empty_like(s)
    d[2:-2] = (8.0 * (s[3:-1] - s[1:-3]) - (s[4:] - s[:-4])) / 12.0
    d[0] = (-25.0 * s[0] + 48.0 * s[1] - 36.0 * s[2] + 16.0 * s[3] - 3.0 * s[4]) / 12.0
    d[1] = (-3.0 * s[0] - 10.0 * s[1] + 18.0 * s[2] - 6.0 * s[3] + s[4]) / 12.0
    d[-1] = (25.0 * s[-1] - 48.0 * s[-2] + 36.0 * s[-3] - 16.0 * s[-4] + 3.0 * s[-5]) / 12.0
    d[-2] = (3.0 * s[-1] + 10.0 * s[-2] - 18.0 * s[-3] + 6.0 * s[-4] - s[-5]) / 12.0
    return d


def unwrapfr(v, period=360.0):
    steps = np.diff(v)
    return v + np.concatenate(([0.0], np.cumsum(-period * rust_round(steps / period))))


def fractional_shift(s, n):
    """frames::calculus::shift with a fractional n (source = destination:
    points whose source lies outside keep their value)."""
    length = len(s)
    whole = math.floor(n)
    t = 1.0 - (n - whole)
    out = s.copy()
    i = np.arange(length)
    a = i - whole - 1
    b = a + 1
    linear = (a >= 0) & (b < length)
    cubic = linear & (a >= 1) & (b + 1 < length)
    lin = linear & ~cubic
    out[lin] = s[a[lin]] * (1.0 - t) + s[b[lin]] * t
    j = a[cubic]
    u = (j.astype(np.float64) + t) - j
    wm = -u * (u - 1.0) * (u - 2.0) / 6.0
    w0 = (u + 1.0) * (u - 1.0) * (u - 2.0) / 2.0
    w1 = -(u + 1.0) * u * (u - 2.0) / 2.0
    w2 = (u + 1.0) * u * (u - 1.0) / 6.0
    out[cubic] = wm * s[j - 1] + w0 * s[j] + w1 * s[j + 1] + w2 * s[j + 2]
    return out


def fourier(theta_deg, p, q):
    """Σ p(n) sin(nθ) + q(n) cos(nθ), each harmonic evaluated directly
    (the memo's fseries/fnseries loop)."""
    n = np.arange(1, len(p) + 1, dtype=np.float64)[:, None]
    x = n * (theta_deg * DEG)[None, :]
    return np.asarray(p) @ np.sin(x) + np.asarray(q) @ np.cos(x)


def butterworth_phase_delay(order, corner_hz, f_hz):
    k = np.arange(order)
    u = (2.0 * k + 1.0) * PI / (2.0 * order)
    x = f_hz / corner_hz
    return float(np.sum(np.arctan2(x - np.cos(u), np.sin(u)))) / (2.0 * PI * f_hz)


def armfit(trial):
    """src/armfit.rs fit_counts: omega0 (rad/s), the fly-back repairs and
    the 6-pole 1 Hz filter's delay at the arm frequency (s)."""
    limit = read_numbers(f"{trial}/limfr")[0]
    d = np.fromfile(f"{trial}/roti.mg2", dtype="<i2").astype(np.float64)
    angle = np.remainder(360.0 - 360.0 * d / limit, 360.0)
    steps = wrap_deg_180(np.diff(angle))
    samples_per_turn = 360.0 / upper_median(steps)
    angle, repaired = flyback(angle)
    unwrapped = np.cumsum(np.concatenate(([angle[0]], wrap_deg_180(np.diff(angle))))) * DEG
    h = min(max(int(math.floor((samples_per_turn - 1.0) / 2.0)), 8), 16)
    used = np.ones(len(angle), dtype=bool)
    used[repaired] = False
    idx = np.nonzero(used)[0]
    th = unwrapped[idx]
    n = np.arange(1, h + 1, dtype=np.float64)
    nth = np.outer(th, n)
    design = np.empty((len(th), 2 + 2 * h))
    design[:, 0] = 1.0
    design[:, 1] = th - th.mean()
    design[:, 2::2] = np.sin(nth) / n
    design[:, 3::2] = -np.cos(nth) / n
    times = idx / 3.0
    coef = np.linalg.solve(design.T @ design, design.T @ times)
    grid = 2.0 * PI * np.arange(1024) / 1024.0
    ng = np.outer(grid, n)
    gfun = coef[1] + np.cos(ng) @ coef[2::2] + np.sin(ng) @ coef[3::2]
    omega = 1.0 / gfun
    mean_omega = omega.mean()
    return {
        "omega0": float(mean_omega),
        "repaired": len(repaired),
        "filter_delay_s": butterworth_phase_delay(6, 1.0, mean_omega / (2.0 * PI)),
    }


# ---- the macros -------------------------------------------------------


def expt(plate, sensor):
    v = dict(ap0=0.0082, thap=114.0, be00=-0.0011, be0=0.0106, thbe=-171.0,
             ga00=-0.0033, ga0=0.0020, thga=-21.0, rx=0.148, rz=0.020)
    if plate == 1 and sensor == 0:
        v["rz"] = -0.005
    if plate == 0:
        v.update(be00=0.0026, ga00=-0.0028, rx=0.175 if sensor == 1 else 0.147, rz=-0.112)
    return v


def watson(trial, frames, arm_delay=None):
    """macros/watson.rhai: frames 1, 2 and 51 over points 1..num (index
    0..num-1), a and b. Returns num."""
    phi = read_i2(f"{trial}/phi.mg2", 2048)
    num = len(phi) - 1
    f2 = phi.copy()
    f2[:num] = (f2[:num] + -1280.9) * 0.021577
    f1 = read_i2(f"{trial}/roti.mg2", num) * (-360.0 / 4092) + 360.0
    f1, _ = flyback(f1)
    if arm_delay is None:
        f1[2:] = f1[:-2].copy()
    else:
        f1 = fractional_shift(unwrapfr(f1), arm_delay)
    f51 = (read_i2(f"{trial}/rate.mg2", num) + -36.0) * -0.007413
    frames[1], frames[2], frames[51] = f1, f2, f51
    frames["a"] = read_numbers(f"{trial}/acoeff")[:8]
    frames["b"] = read_numbers(f"{trial}/bcoeff")[:8]
    return num


def accs(frames, v, freq, num):
    """macros/accs.rhai over points 3..num; frame F is f[F] on that range."""
    r = slice(2, num)
    f = {1: frames[1][r], 2: frames[2][r]}
    freqsq = freq * freq
    rbig = 0.7523
    th = f[1] * DEG
    f[10], f[11] = np.sin(th), np.cos(th)
    t = np.sin((f[1] + -1 * v["thga"]) * DEG) * v["ga0"]
    f[21] = t
    f[12] = t + v["ga00"]
    f[16] = f[12] * (180 / PI)
    f[6] = f[2] + f[16]
    t = np.sin((f[1] + -1 * v["thbe"]) * DEG) * v["be0"]
    f[19], f[20] = t, t
    f[13] = t + v["be00"]
    f[17] = f[13] * (180 / PI)
    f[14] = f[10] * (freqsq * rbig)
    f[15] = f[11] * (freqsq * rbig)
    f[18] = np.sin((f[1] + -1 * v["thap"]) * DEG)
    f[3] = f[18] * v["ap0"]
    f[4] = f[3] * (180 / PI)
    f[5] = f[2] + f[4]
    f[18] = f[3] * (freqsq * v["rx"])
    f[19] = f[19] * (freqsq * v["rx"])
    f[20] = f[20] * (freqsq * v["rz"])
    f[21] = f[21] * (freqsq * v["rz"])
    a, b = frames["a"], frames["b"]
    n = np.arange(1, 9)
    f[22] = fourier(f[1], a, b)
    f[23] = fourier(f[1], -1 * n * b, n * a)
    f[24] = (f[14] * f[22]) * -2 + f[15] * f[23] - f[14] - f[18] + f[21]
    f[25] = (f[15] * f[22]) * -2 - f[14] * f[23] - f[15] + f[19]
    s5, c5 = np.sin(f[5] * DEG), np.cos(f[5] * DEG)
    f[26] = f[20] * c5 - f[24] * s5
    f[27] = f[20] * s5 + f[24] * c5
    f[28] = f[16] * c5 + f[17] * s5
    f[29] = f[17] * c5 - f[16] * s5
    f[9] = derivx(f[2]) * 3
    s6, f[7] = np.sin(f[6] * DEG), np.cos(f[6] * DEG)
    f[30] = f[25] + G
    f[31] = f[30] - f[12] * f[24]
    f[32] = f[27] + (f[28] * (PI / 180)) * f[30]
    f[33] = f[26] + (f[29] * (PI / 180)) * f[30]
    f[34] = f[24] + f[3] * f[20]
    f[35] = f[20] - f[3] * f[24]
    f[36] = f[34] * f[7] + f[30] * s6
    f[38] = f[30] * f[7] - f[24] * s6
    f[39] = f[4] * f[7] - f[17] * s6
    f[37] = f[35] + f[13] * f[30]
    f[8] = f[9] * (PI / 180)
    f[40] = f[34] * (180 / PI / G) + f[6]
    return f


def sample_std(v):
    return float(np.std(v, ddof=1))


def regress_slope(x, y):
    dx, dy = x - x.mean(), y - y.mean()
    return float(np.dot(dx, dy) / np.dot(dx, dx))


def analyse(trial, arm_delay=None, freq=None):
    frames = {}
    plate = table_plate(trial)
    v = expt(plate, 0)
    num = watson(trial, frames, arm_delay)
    if freq is None:
        freq = read_numbers(f"{trial}/freq")[0]
    f = accs(frames, v, freq, num)
    k = slice(2, None)  # accs's point(5, num): points 5.. of the 3..num slice
    rate = frames[51][4:num]
    f9 = f[9][k]
    return f, num, {
        "rate_amplitude": sample_std(f9) * math.sqrt(2.0),
        "rate_rms_diff": sample_std(rate - f9),
        "slope": regress_slope(rate, f9),
    }


# ---- the CSV, as src/io/csv.rs writes it -----------------------------


def display_column(values):
    """Rust's Display of each f64: shortest round-trip digits, `5` for 5.0,
    never an exponent."""
    out = []
    for x in values.tolist():
        s = repr(x)
        if "e" in s:
            s = np.format_float_positional(x, unique=True, trim="-")
        elif s.endswith(".0"):
            s = s[:-2]
        out.append(s)
    return out


def write_dump(path, f, num):
    points = np.arange(5, num + 1)
    # the trial clock: point p at (p - 1)/3 s, setto(4/3, (num-1)/3) as the
    # sensor macros keep it (docs/porting-notes.md)
    x_first, step = 4 / 3.0, ((num - 1) / 3.0 - 4 / 3.0) / (num - 5)
    x = x_first + (points - 5).astype(np.float64) * step
    columns = [[str(p) for p in points.tolist()], display_column(x)]
    for k in range(1, 41):
        # points 5..num of the 3..num slice; + 0.0 turns -0 into 0, as ours
        columns.append(display_column(f[k][2:] + 0.0))
    header = "point,x," + ",".join(f"f{k}" for k in range(1, 41))
    with open(path, "w") as out:
        out.write(header + "\n")
        out.write("\n".join(map(",".join, zip(*columns))))
        out.write("\n")


def run(trial, dump):
    f, num, res = analyse(trial)
    print(f"rate_amplitude = {res['rate_amplitude']!r}")
    print(f"rate_rms_diff = {res['rate_rms_diff']!r}")
    print(f"scale_correction = {res['slope']!r}")
    print(f"scale_deg_s_per_v = {3.0 * res['slope']!r}")
    write_dump(dump, f, num)


def batch(runs, summary, trials):
    def once():
        rows = []
        for trial in trials:
            fit = armfit(trial)
            _, _, res = analyse(trial, arm_delay=fit["filter_delay_s"] * 3.0, freq=fit["omega0"])
            rows.append((trial.rstrip("/").split("/")[-1], fit["omega0"], fit["repaired"],
                         res["rate_rms_diff"], 3.0 * res["slope"]))
        with open(summary, "w") as out:
            out.write("trial,omega0,repaired,rate_rms_diff,scale_deg_s_per_v\n")
            for r in rows:
                out.write(f"{r[0]},{r[1]!r},{r[2]},{r[3]!r},{r[4]!r}\n")

    once()
    times = []
    for _ in range(runs):
        t0 = time.perf_counter()
        once()
        times.append(time.perf_counter() - t0)
    times.sort()
    ms = times[len(times) // 2] * 1e3 / len(trials)
    print(f"numpy_batch_ms_per_trial {ms:.3f} trials {len(trials)}")


if __name__ == "__main__":
    if sys.argv[1] == "run":
        run(sys.argv[2], sys.argv[3])
    elif sys.argv[1] == "batch":
        batch(int(sys.argv[2]), sys.argv[3], sys.argv[4:])
    else:
        sys.exit(__doc__)
