"""A lift in 3D: case 2, scenario seed 3, written as one HTML file that opens in any browser without a server.

Needs the view and env extras (`pip install "robocrane[view]"`). Writes crane.html (one configuration of the
crane) and lift.html (the site, the containers, the target and the crane animated through the scripted
planner's lift; the Animations panel of the page replays and scrubs it), and prints what it wrote.

    python examples/view_lift.py
"""

from __future__ import annotations

import math

import robocrane
from robocrane.viewer import show, show_lift, write_html


def main() -> None:
    crane = robocrane.copma510()
    q = [math.radians(30), math.radians(-40), math.radians(80), 5.0, 1.0, 1.0, 0.0]
    print("wrote", write_html(show(crane, q), "crane.html"))
    vis = show_lift(2, 3, policy="scripted")  # a meshcat.Visualizer; vis.render_static() shows it in a notebook
    print("wrote", write_html(vis, "lift.html"))


if __name__ == "__main__":
    main()
