"""docs/cli.md is generated from the commands' --help: this test fails when it is stale."""

from __future__ import annotations

import importlib.util
from pathlib import Path
from types import ModuleType

TOOL = Path(__file__).resolve().parents[1] / "tools" / "gen_cli_docs.py"


def _load_tool() -> ModuleType:
    spec = importlib.util.spec_from_file_location("gen_cli_docs", TOOL)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_cli_docs_are_up_to_date() -> None:
    tool = _load_tool()
    current = tool.DOCS_PATH.read_text() if tool.DOCS_PATH.exists() else ""
    assert current == tool.render(), "docs/cli.md is stale: run python tools/gen_cli_docs.py"


def test_cli_docs_cover_every_command() -> None:
    tool = _load_tool()
    text = tool.render()
    for command in ("fk", "info", "urdf", "ik", "workspace"):
        assert f"\n## robocrane {command}\n" in text
        assert f"Usage: robocrane {command} [OPTIONS]" in text
