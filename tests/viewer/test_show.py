"""``show(crane, q)``: checked input, a visualizer holding the crane at ``q``, and the rope's option."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("meshcat")

import umsgpack  # noqa: E402

from robocrane.errors import InvalidInputError, JointLimitError  # noqa: E402
from robocrane.viewer import show  # noqa: E402


def _sent(vis) -> dict[tuple[str, str], dict]:
    return {(c["type"], c["path"] + "." + c.get("property", "")): c
            for c in (umsgpack.unpackb(b) for b in vis.window.commands())}


def test_tip_section_ends_at_the_boom_tip(crane) -> None:
    q = crane.home + np.array([0.3, 0.2, 0.1, 1.0, 0.5, 0.5, 0.5])
    sent = _sent(show(crane, q, rope_length=4.0))
    matrix = np.array(sent[("set_transform", "/meshcat/robocrane/crane/tele4.")]["matrix"]).reshape(4, 4).T
    end = matrix[:3, 3] + matrix[:3, 2] / 2  # the unit box's +z face: its z column carries the section's length
    np.testing.assert_allclose(end, crane.position(q), atol=1e-9)
    hook = np.array(sent[("set_transform", "/meshcat/robocrane/rigging/hook.")]["matrix"]).reshape(4, 4).T
    np.testing.assert_allclose(hook[:3, 3], crane.position(q) - [0.0, 0.0, 4.0], atol=1e-9)
    assert ("set_property", "/meshcat/robocrane/rigging/rope.visible") not in sent


def test_no_rope(crane) -> None:
    sent = _sent(show(crane, crane.home, rope_length=None))
    assert sent[("set_property", "/meshcat/robocrane/rigging/rope.visible")]["value"] is False


def test_bad_input(crane) -> None:
    with pytest.raises(JointLimitError):
        show(crane, crane.home + [0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    with pytest.raises(InvalidInputError, match=r"^show draws one configuration: q must have shape \(7,\), got"):
        show(crane, [crane.home, crane.home])
    with pytest.raises(InvalidInputError, match=r"^rope_length must be >= 0 m, got -1"):
        show(crane, crane.home, rope_length=-1.0)
    with pytest.raises(InvalidInputError, match="q"):
        show(crane, [0.0, np.nan, 0.0, 3.2, 0.0, 0.0, 0.0])
