"""``FIELD=VALUE`` overrides of :class:`~robocrane.rl.config.PPOConfig`, as ``robocrane train --set`` and sweep
files give them (no torch).

Each text names one field and a value of that field's type: ``true``/``false`` (also ``1``/``0``,
``on``/``off``) for the switches, an integer or a number for the sizes and coefficients, a name for
``activation``. The value's range is checked where the config is built (:meth:`PPOConfig.replace`).

>>> parse_overrides(["hidden=128", "obs_norm=on"])
{'hidden': 128, 'obs_norm': True}
>>> format_overrides({"adam_eps": 1e-8, "norm_adv": False})
('adam_eps=1e-08', 'norm_adv=false')
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable, Mapping
from typing import Any

from robocrane.errors import InvalidInputError
from robocrane.rl.config import PPOConfig

__all__ = ["field_types", "format_overrides", "parse_overrides"]

_TRUE, _FALSE = ("true", "1", "on"), ("false", "0", "off")


def field_types() -> dict[str, type]:
    """PPOConfig field name -> the Python type of its value (bool, int, float or str)."""
    default = PPOConfig()
    return {f.name: type(getattr(default, f.name)) for f in dataclasses.fields(PPOConfig)}


def parse_overrides(items: Iterable[str]) -> dict[str, Any]:
    """``FIELD=VALUE`` texts -> typed PPOConfig changes (a later text for one field wins).

    Raises:
        InvalidInputError: For a text without ``=``, an unknown field, or a value not of the field's type.
    """
    types = field_types()
    changes: dict[str, Any] = {}
    for item in items:
        key, sep, text = str(item).partition("=")
        if not sep or key not in types:
            raise InvalidInputError(f"expected KEY=VALUE with KEY one of {', '.join(types)}, got {item!r}")
        kind = types[key]
        try:
            if kind is bool:
                if text.lower() not in _TRUE + _FALSE:
                    raise ValueError(text)
                changes[key] = text.lower() in _TRUE
            else:
                changes[key] = kind(text)
        except ValueError:
            raise InvalidInputError(f"{key} takes a {kind.__name__} value, got {text!r}") from None
    return changes


def format_overrides(changes: Mapping[str, Any]) -> tuple[str, ...]:
    """Typed changes -> their canonical ``FIELD=VALUE`` texts, sorted by field (``parse_overrides`` reads them back)."""
    return tuple(f"{key}={_text(changes[key])}" for key in sorted(changes))


def _text(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    return str(value)
