"""robocrane._files: every failed write is one ModelFileError naming the file, and nothing is left half-written."""

from __future__ import annotations

from pathlib import Path

import pytest
from matplotlib.figure import Figure

from robocrane._files import make_folder, open_output, output_file, save_figure
from robocrane.errors import ModelFileError

PNG = b"\x89PNG\r\n\x1a\n"


def test_output_file_turns_os_errors_into_one_message(tmp_path: Path) -> None:
    blocker = tmp_path / "a-file"
    blocker.write_text("x")
    message = r"cannot write the thing to .*a-file/out\.txt: .*a-file exists and is not a folder"
    with pytest.raises(ModelFileError, match=message):
        with output_file(blocker / "out.txt", "the thing", make_parents=True) as target:
            target.write_text("never")
    with pytest.raises(ModelFileError, match="No such file or directory"):
        with output_file(tmp_path / "missing" / "out.txt", "the thing") as target:
            target.write_text("never")
    assert not (tmp_path / "missing").exists()  # without make_parents no folder is made
    with pytest.raises(ModelFileError, match="Is a directory"):
        with output_file(tmp_path, "the thing") as target:
            target.write_text("never")
    with output_file(tmp_path / "new" / "deeper" / "out.txt", "the thing", make_parents=True) as target:
        target.write_text("ok")
    assert (tmp_path / "new" / "deeper" / "out.txt").read_text() == "ok"


def test_other_errors_pass_through(tmp_path: Path) -> None:
    with pytest.raises(KeyError):
        with output_file(tmp_path / "out.txt", "the thing"):
            raise KeyError("not a file error")


def test_make_folder(tmp_path: Path) -> None:
    assert make_folder(tmp_path / "a" / "b", "the run folder").is_dir()
    (tmp_path / "f").write_text("x")
    with pytest.raises(ModelFileError, match=r"cannot create the run folder .*f/run: .*f exists and is not a folder"):
        make_folder(tmp_path / "f" / "run", "the run folder")


def test_save_figure_checks_the_format_before_writing(tmp_path: Path) -> None:
    fig = Figure(figsize=(2, 1))
    fig.subplots().plot([0, 1], [1, 0])
    written = save_figure(fig, tmp_path / "plot.png", dpi=50)
    assert written == tmp_path / "plot.png" and written.read_bytes()[:8] == PNG
    assert save_figure(fig, tmp_path / "plot.svg").read_text().lstrip().startswith("<?xml")
    for name, shown in (("plot.xyz", "'.xyz'"), ("plot", "no suffix")):
        with pytest.raises(ModelFileError, match=f"{shown} is not an image format matplotlib writes"):
            save_figure(fig, tmp_path / "sub" / name, make_parents=True)
    assert not (tmp_path / "sub").exists()  # refused before any folder was made


def _leftovers(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if p.name.endswith(".tmp"))


def test_output_file_is_atomic_issue_14(tmp_path: Path) -> None:
    old = tmp_path / "out.csv"
    old.write_text("old content\n")
    old.chmod(0o640)
    with pytest.raises(KeyboardInterrupt):  # Ctrl-C in the middle of the write
        with output_file(old, "the table") as temporary:
            assert temporary.parent == tmp_path and temporary != old
            temporary.write_text("half of the new")
            raise KeyboardInterrupt
    assert old.read_text() == "old content\n" and _leftovers(tmp_path) == []
    with pytest.raises(ModelFileError, match=r"cannot write the table to .*out\.csv: No space left on device"):
        with output_file(old, "the table") as temporary:
            raise OSError(28, "No space left on device")
    assert old.read_text() == "old content\n" and _leftovers(tmp_path) == []
    with output_file(old, "the table") as temporary:
        temporary.write_text("new content\n")
        assert old.read_text() == "old content\n"  # replaced only when the block ends
    assert old.read_text() == "new content\n" and _leftovers(tmp_path) == []
    assert old.stat().st_mode & 0o777 == 0o640  # the replaced file's mode is kept


def test_output_file_follows_links_and_writes_devices_in_place(tmp_path: Path) -> None:
    real = tmp_path / "real.txt"
    real.write_text("old")
    link = tmp_path / "link.txt"
    link.symlink_to(real)
    with open_output(link, "the text") as handle:
        handle.write("new")
    assert link.is_symlink() and real.read_text() == "new"
    with output_file("/dev/null", "the text") as target:
        assert target == Path("/dev/null")  # a device cannot be renamed over: written in place
        target.write_text("discarded")
    assert Path("/dev/null").is_char_device()
    with pytest.raises(ModelFileError, match="cannot write the text to /dev/full: No space left on device"):
        with open_output("/dev/full", "the text") as handle:
            handle.write("x" * 100_000)
