"""Load the COPMA 510 crane, run forward kinematics, export a URDF and check it in Pinocchio.

    python examples/crane_fk_urdf.py
"""

from __future__ import annotations

import math
import tempfile
from pathlib import Path

import numpy as np
import pinocchio as pin

import robocrane

crane = robocrane.copma510()
print(crane, "joints:", ", ".join(crane.joint_names))

# Forward kinematics: q = [theta1, theta2, theta3, d4, d5, d6, d7] in rad and m.
q = np.array([math.radians(30), math.radians(-40), math.radians(70), 4.0, 1.0, 0.5, 0.0])
pose = crane.fk(q)                   # 4x4 boom-tip pose, equations 3-6
print("boom tip [m]:", np.round(crane.position(q), 4))
print("boom axis (z of the tip frame):", np.round(pose[:3, 2], 4))

# Export the URDF, load it in Pinocchio and compare on random configurations within the limits.
with tempfile.TemporaryDirectory() as tmp:
    path = crane.to_urdf(Path(tmp) / "copma510.urdf")
    model = pin.buildModelFromUrdf(str(path))
data = model.createData()
tip = model.getFrameId("boom_tip")

configurations = crane.random_configurations(1000, np.random.default_rng(0))
ours = crane.fk(configurations)
worst = 0.0
for qi, expected in zip(configurations, ours, strict=True):
    pin.forwardKinematics(model, data, qi)
    worst = max(worst, float(np.abs(pin.updateFramePlacement(model, data, tip).homogeneous - expected).max()))
print(f"Pinocchio vs robocrane on {len(configurations)} configurations: largest difference {worst:.1e}")
if worst > 1e-12:
    raise SystemExit("the exported URDF disagrees with robocrane's FK")
