#!/usr/bin/env python3
"""Pitch and roll errors of examples/imu_fusion.rhai's Mahony filter and of
x-io's Fusion AHRS (PyPI `imufusion`) on the same imu.csv, both against the
twin's truth (truth.csv, 3 Hz, rig time; the logger's clock reads rig time
plus `clock_offset_s` from trial.toml). For the closing note, not for tests:

    pip install imufusion numpy
    magic simulate --sensor-file sensors/mems_imu.toml --table vert \
        --arm-hz 0.16 --table-hz 0.2 --out /tmp/imu1
    magic armfit /tmp/imu1
    magic run examples/imu_fusion.rhai --data /tmp/imu1 --out /tmp/imu1_out
    python3 benches/compare/imufusion_pitch.py /tmp/imu1 /tmp/imu1_out
"""
import sys, tomllib
import numpy as np
import imufusion

trial, out = sys.argv[1], sys.argv[2]
offset = tomllib.load(open(f"{trial}/trial.toml", "rb"))["logger"]["clock_offset_s"]
imu = np.genfromtxt(f"{trial}/imu.csv", delimiter=",", names=True)
truth = np.genfromtxt(f"{trial}/truth.csv", delimiter=",", names=True)
ours = np.genfromtxt(f"{out}/imu_attitude.csv", delimiter=",", names=True)
t_log = imu["t"]
dt = t_log[1] - t_log[0]
G = 9.80665  # Fusion takes g units; the figure only scales the vector

def errors(t_est, pitch, roll, skip_s=10.0):
    """RMS of estimate − truth at the truth's instants, edges skipped."""
    t_rig = truth["t_s"]
    keep = (t_rig + offset > t_est[0] + skip_s) & (t_rig + offset < t_est[-1] - skip_s)
    p = np.interp(t_rig[keep] + offset, t_est, pitch) - truth["pitch_deg"][keep]
    r = np.interp(t_rig[keep] + offset, t_est, roll) - truth["roll_deg"][keep]
    return np.sqrt(np.mean(p**2)), np.sqrt(np.mean(r**2))

def fusion(gain, rejection):
    ahrs = imufusion.Ahrs()
    settings = imufusion.AhrsSettings()
    settings.convention = imufusion.CONVENTION_NED
    settings.gain = gain
    settings.gyroscope_range = 250.0
    settings.acceleration_rejection = rejection
    settings.magnetic_rejection = 0.0
    settings.sample_rate = int(round(1 / dt))
    settings.rejection_timeout = int(5 / dt)
    ahrs.set_settings(settings)
    gyro = np.column_stack([imu["gx"], imu["gy"], imu["gz"]])
    # Fusion's NED convention takes the specific force in g along the
    # forward-right-down axes (z reads −1 at rest and level), as logged.
    acc = np.column_stack([imu["ax"], imu["ay"], imu["az"]]) / G
    pitch = np.empty(len(t_log)); roll = np.empty(len(t_log))
    for i in range(len(t_log)):
        ahrs.update_no_magnetometer(gyro[i], acc[i])
        e = imufusion.quaternion_to_euler(ahrs.get_quaternion())  # roll, pitch, yaw (deg)
        roll[i], pitch[i] = e[0], e[1]
    # The memo's roll is starboard-up; FRD roll is starboard-down.
    return pitch, -roll

print(f"ours (Mahony in the script): pitch {errors(ours['x'], ours['f76'], ours['f77'])[0]:.3f} deg RMS, roll {errors(ours['x'], ours['f76'], ours['f77'])[1]:.3f}")
for gain, rejection in [(0.5, 10.0), (0.5, 0.0), (0.1, 10.0), (0.02, 0.0)]:
    p, r = fusion(gain, rejection)
    ep, er = errors(t_log, p, r)
    print(f"Fusion AHRS gain {gain}, acceleration rejection {rejection} deg: pitch {ep:.3f} deg RMS, roll {er:.3f}")
