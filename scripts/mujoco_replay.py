"""Replays a time series open loop in MuJoCo: loads an MJCF model written
by `reach model export --format mjcf`, starts from the series' first
state, applies each row's torques for one step, and prints the largest
difference (rad) between MuJoCo's joint angles and the series' over the
run. The model's joints are its only degrees of freedom and actuators (its
target is a mocap body, which has none), so qpos, qvel and ctrl are the
series' theta, omega and tau in order. Used by tests/model_files.rs; run as
    python mujoco_replay.py MODEL.xml SERIES.csv
"""
import csv
import sys

import mujoco


def main(model_path, csv_path):
    model = mujoco.MjModel.from_xml_path(model_path)
    data = mujoco.MjData(model)
    with open(csv_path) as f:
        rows = list(csv.DictReader(f))
    n = model.nq
    theta = [[float(r[f"theta{i + 1}"]) for i in range(n)] for r in rows]
    omega = [[float(r[f"omega{i + 1}"]) for i in range(n)] for r in rows]
    tau = [[float(r[f"tau{i + 1}"]) for i in range(n)] for r in rows]
    data.qpos[:] = theta[0]
    data.qvel[:] = omega[0]
    worst = 0.0
    for k in range(len(rows) - 1):
        data.ctrl[:] = tau[k]
        mujoco.mj_step(model, data)
        for i in range(n):
            worst = max(worst, abs(data.qpos[i] - theta[k + 1][i]))
    print(f"{worst:.3e}")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
