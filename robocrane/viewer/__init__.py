"""A 3D view of the crane and the lift in a browser, through meshcat (optional extra ``robocrane[view]``).

- :func:`show`: one configuration of the crane, its rope and hook.
- :func:`show_lift`: a lift of the lifting environment on its site, animated in time.
- :func:`write_html`: the view as one self-contained HTML file; :func:`serve`: the same page on localhost.

Both ``show`` functions return a :class:`meshcat.Visualizer`; by default it records the scene in memory
(no server: :class:`SceneRecorder`), and ``vis=meshcat.Visualizer()`` draws into a live meshcat server
instead. See docs/viewer.md.
"""

from __future__ import annotations

try:
    import meshcat as _meshcat  # noqa: F401
except ImportError as _exc:  # pragma: no cover - exercised without the extra
    from robocrane.errors import BackendUnavailableError

    raise BackendUnavailableError('robocrane.viewer needs meshcat: pip install "robocrane[view]"') from _exc

from robocrane.viewer.lift import LiftRecord, draw_lift, record_lift, show_lift
from robocrane.viewer.recorder import SceneRecorder, offline_visualizer, write_html
from robocrane.viewer.scene import Camera
from robocrane.viewer.show import show
from robocrane.viewer.trajectory import JointTrajectory, read_trajectory

__all__ = ["Camera", "JointTrajectory", "LiftRecord", "SceneRecorder", "draw_lift", "offline_visualizer",
           "read_trajectory", "record_lift", "show", "show_lift", "write_html"]
