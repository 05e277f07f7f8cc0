"""Fixtures of the env tests: environments are built once per session (their scenario pools are cached)."""

from __future__ import annotations

import pytest

pytest.importorskip("gymnasium")
