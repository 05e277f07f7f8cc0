"""The IK backends, imported on first use; this package's ``BACKENDS`` is their registry."""

#: name -> "module:Class", imported on first use so pinocchio and placo load only when asked for.
BACKENDS: dict[str, str] = {
    "closed-form": "robocrane.kinematics.backends.closed_form:ClosedFormBackend",
    "qp": "robocrane.kinematics.backends.qp:QPBackend",
    "pinocchio": "robocrane.kinematics.backends.pinocchio:PinocchioBackend",
    "placo": "robocrane.kinematics.backends.placo:PlacoBackend",
}
