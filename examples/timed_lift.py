"""A lift's joint path timed within the crane's speeds, with the load's swing and the load chart along it.

Needs the motion extra (`pip install "robocrane[motion]"`: toppra). Reads the 20 waypoints of a scripted case-2
lift (lift_path.csv beside this script, SI units), times them as fast as the COPMA 510's velocity and
acceleration limits allow, follows a 2.7 t module swinging 6.5 m under the boom tip, and draws it all to
timed_lift.png.

    python examples/timed_lift.py
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

import robocrane
from robocrane.motion import swing, time_parametrize, utilization
from robocrane.motion.plot import plot_trajectory

PATH = Path(__file__).resolve().parent / "lift_path.csv"


def main() -> None:
    crane = robocrane.copma510()
    path_q = np.loadtxt(PATH, delimiter=",", skiprows=1)  # columns q1..q7 [rad, m]
    traj = time_parametrize(crane, path_q)                # 50 Hz samples, rest to rest
    v_ratio, a_ratio = traj.limit_ratios()
    print(f"{len(path_q)} waypoints -> {traj.duration:.1f} s; largest speed {v_ratio.max():.3f}, "
          f"acceleration {a_ratio.max():.3f} of their limits")
    load = swing(traj, rope_length=6.5)
    print(f"swing: peak {math.degrees(load.peak):.1f} deg, {math.degrees(load.residual):.1f} deg after the motion")
    util = utilization(crane, traj.q, mass_kg=2700.0)
    print(f"load chart: up to {util.max():.2f} of the rated capacity")
    plot_trajectory(traj, "timed_lift.png", swing=load, utilization=util, mass_kg=2700.0)


if __name__ == "__main__":
    main()
