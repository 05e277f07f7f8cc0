"""FIELD=VALUE overrides: typed by the PPOConfig field they name, written back canonically."""

from __future__ import annotations

import dataclasses

import pytest

from robocrane.errors import InvalidInputError
from robocrane.rl.config import PPOConfig
from robocrane.rl.overrides import field_types, format_overrides, parse_overrides


def test_values_take_the_type_of_their_field():
    changes = parse_overrides(["num_envs=8", "learning_rate=1e-3", "activation=relu", "norm_adv=off", "obs_norm=1"])
    assert changes == {"num_envs": 8, "learning_rate": 0.001, "activation": "relu", "norm_adv": False,
                       "obs_norm": True}
    assert [type(v) for v in changes.values()] == [int, float, str, bool, bool]
    assert PPOConfig().replace(**changes).num_envs == 8


def test_every_field_is_known():
    assert list(field_types()) == [f.name for f in dataclasses.fields(PPOConfig)]


def test_a_later_text_for_one_field_wins():
    assert parse_overrides(["hidden=8", "hidden=16"]) == {"hidden": 16}


@pytest.mark.parametrize(("item", "message"), [
    ("hidden", "expected KEY=VALUE with KEY one of num_envs, num_steps"),
    ("width=3", "expected KEY=VALUE with KEY one of num_envs"),
    ("hidden=3.5", "hidden takes a int value, got '3.5'"),
    ("grad_clip=maybe", "grad_clip takes a bool value, got 'maybe'"),
    ("gamma=high", "gamma takes a float value, got 'high'"),
])
def test_bad_texts_are_refused(item, message):
    with pytest.raises(InvalidInputError, match=message.replace("(", r"\(").replace(".", r"\.")):
        parse_overrides([item])


def test_formatting_reads_back_to_the_same_changes():
    changes = {"norm_adv": False, "adam_eps": 1e-8, "hidden": 32, "activation": "relu", "init_log_std": -1.0}
    texts = format_overrides(changes)
    assert texts == ("activation=relu", "adam_eps=1e-08", "hidden=32", "init_log_std=-1.0", "norm_adv=false")
    assert parse_overrides(texts) == changes
