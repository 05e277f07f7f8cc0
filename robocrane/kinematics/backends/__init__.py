"""IK backends, each imported lazily through :data:`robocrane.kinematics.ik.BACKENDS`."""
