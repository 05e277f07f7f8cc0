"""Trajectory CSV files: a good file reads back exactly; every broken rule is one ModelFileError naming the line."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("meshcat")

from robocrane.errors import ModelFileError  # noqa: E402
from robocrane.viewer.trajectory import COLUMNS, COLUMNS_WITH_VELOCITIES, read_trajectory  # noqa: E402

HOME = "0,-0.7853981633974483,0.7853981633974483,3.2,0,0,0"


def _write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "traj.csv"
    path.write_text(text)
    return path


def test_reads_times_joints_and_velocities(crane, tmp_path) -> None:
    text = ",".join(COLUMNS_WITH_VELOCITIES) + "\n" + f"0,{HOME},{','.join(['0'] * 7)}\n" \
        + "0.5,0.1,-0.7,0.8,3.5,0.2,0,0,0.2,0.1,0.05,0.6,0.4,0,0\n\n"
    traj = read_trajectory(_write(tmp_path, text), crane)
    np.testing.assert_array_equal(traj.t, [0.0, 0.5])
    np.testing.assert_allclose(traj.q[0], crane.home, rtol=0, atol=1e-15)
    np.testing.assert_array_equal(traj.q[1], [0.1, -0.7, 0.8, 3.5, 0.2, 0, 0])
    assert traj.qd is not None and traj.qd[1].tolist() == [0.2, 0.1, 0.05, 0.6, 0.4, 0, 0]
    plain = read_trajectory(_write(tmp_path, ",".join(COLUMNS) + f"\n0,{HOME}\n"), crane)
    assert plain.qd is None and plain.q.shape == (1, 7)


@pytest.mark.parametrize(("text", "message"), [
    ("", " is empty: expected the header t,q1,q2,q3,q4,q5,q6,q7 and rows"),
    ("t,q1,q2\n0,1,2\n", ": the header must be t,q1,q2,q3,q4,q5,q6,q7 (then optionally qd1,...,qd7), got t,q1,q2"),
    (",".join(COLUMNS) + "\n", " has a header and no rows"),
    (",".join(COLUMNS) + f"\n0,{HOME}\n1,0,0\n", ", line 3: 3 values, expected 8"),
    (",".join(COLUMNS) + f"\n0,{HOME}\n1,nan,-0.7,0.7,3.2,0,0,0\n", ", line 3: q1 = nan is not finite"),
    (",".join(COLUMNS) + f"\n0,{HOME}\n1,0,-0.7,0.7,inf,0,0,0\n", ", line 3: q4 = inf is not finite"),
    (",".join(COLUMNS) + f"\n0,{HOME}\nx,{HOME}\n", ", line 3: t = 'x' is not a number"),
    (",".join(COLUMNS) + f"\n0,{HOME}\n1,{HOME}\n1,{HOME}\n", ", line 4: the time must increase, got t = 1 s after "
                                                              "t = 1 s"),
    (",".join(COLUMNS) + f"\n2,{HOME}\n1,{HOME}\n", ", line 3: the time must increase, got t = 1 s after t = 2 s"),
])
def test_broken_files_are_one_error(crane, tmp_path, text: str, message: str) -> None:
    path = _write(tmp_path, text)
    with pytest.raises(ModelFileError) as err:
        read_trajectory(path, crane)
    assert str(err.value) == f"trajectory {path}{message}"


def test_out_of_limit_joint_names_the_line(crane, tmp_path) -> None:
    path = _write(tmp_path, ",".join(COLUMNS) + f"\n0,{HOME}\n1,0,{math.radians(30)},0,3.2,0,0,0\n")
    with pytest.raises(ModelFileError, match=rf"^trajectory {path}, line 3: .*luff"):
        read_trajectory(path, crane)


def test_unreadable_file(crane, tmp_path) -> None:
    with pytest.raises(ModelFileError) as err:
        read_trajectory(tmp_path / "missing.csv", crane)
    assert str(err.value) == f"cannot read the trajectory {tmp_path / 'missing.csv'}: No such file or directory"
    with pytest.raises(ModelFileError, match="cannot read the trajectory .*: Is a directory"):
        read_trajectory(tmp_path, crane)
    binary = tmp_path / "binary.csv"
    binary.write_bytes(b"\xff\xfe\x00t,q1")
    with pytest.raises(ModelFileError, match="cannot read the trajectory"):
        read_trajectory(binary, crane)
