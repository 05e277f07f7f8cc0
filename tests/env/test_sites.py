"""Site files: the four cases as the issue describes them, and clear errors for malformed files."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import robocrane
from robocrane.env.scenarios import sample_scenarios
from robocrane.env.sites import builtin_site, load_site
from robocrane.env.world import LiftWorld
from robocrane.errors import InvalidInputError, ModelFileError

SITES = Path(__file__).resolve().parents[2] / "robocrane" / "env" / "sites"


def test_cases_use_the_papers_setups() -> None:
    assert builtin_site(1).case_setups == (1, 3, 4, 6)
    assert builtin_site(2).case_setups == (2, 5, 7, 8)
    assert builtin_site(3).case_setups == (1, 3, 4, 6)
    for case in (1, 2, 3, 4):
        site = builtin_site(case)
        assert site.case == case and len(site.setups) == 8
        assert all(len(site.setup(i).slots) > 0 for i in site.case_setups)


def test_case_obstacles() -> None:
    kinds = {c: builtin_site(c).box_kinds for c in (1, 2, 3, 4)}
    assert "wall" not in kinds[1] and "wall" in kinds[2]                           # case 2: the central wall
    assert kinds[3].count("guardrail") == 1 and kinds[3].count("timber") >= 3     # case 3: guardrail, timber
    assert kinds[3].count("module") == kinds[1].count("module")                   # on case 1's building
    assert kinds[4].count("module") > kinds[1].count("module")                    # case 4: a larger building
    wall_index = kinds[2].index("wall")
    site2 = builtin_site(2)
    assert site2.box_hi[wall_index, 2] > site2.box_hi[:wall_index, 2].max()       # above the structure


def test_storey_maps_become_modules() -> None:
    site = builtin_site(1)
    modules = np.array([k == "module" for k in site.box_kinds])
    assert modules.sum() == 36 + 36 + 12  # two full storeys of 6 x 6 and 12 placed on storey 3
    np.testing.assert_allclose(site.box_hi[modules] - site.box_lo[modules], np.tile([6.0, 2.5, 3.0], (84, 1)))
    assert site.merged_lo.shape[0] < 10  # merged for the distances, same union (tests/env/test_geometry.py)
    slot = site.setup(1).slots
    np.testing.assert_allclose(slot, [[3.0, 1.25, 6.0], [9.0, 1.25, 6.0]])  # row 5 "11....", floor at 6 m


@pytest.mark.parametrize("case", [1, 2, 3, 4])
def test_scenarios_follow_the_rules(case: int, rng: np.random.Generator) -> None:
    world = LiftWorld(builtin_site(case), robocrane.copma510())
    scen = sample_scenarios(world, rng, 3000)
    assert len(scen) > 300
    lifted = scen.start - [0.0, 0.0, world.half[2] + world.site.start_clearance]
    pair = np.linalg.norm(np.maximum(np.abs(lifted[:, None] - scen.others) - world.size, 0.0), axis=2)
    assert pair.min() >= 1.2 and pair.max() <= 27.0   # section 5.1: 1.2 m to 27 m
    base = world.setups["slew_axis"][scen.setup_row]
    r_lifted = np.hypot(*(lifted[:, :2] - base).T)
    r_others = np.hypot(*np.moveaxis(scen.others[:, :, :2] - base[:, None], 2, 0))
    assert np.all(r_lifted[:, None] <= r_others)     # the crane lifts the nearest container
    assert set(np.unique(scen.setup_row)) == {world.setup_index(i) for i in world.site.case_setups}


def test_container_mass() -> None:
    for case in (1, 2, 3, 4):
        assert builtin_site(case).container_mass == 2700.0  # a light timber-frame module (docs/paper-notes.md)


def test_the_chart_lifts_the_container_over_every_pool_scenario() -> None:
    # The lifted container is farthest from the slew axis at the start of the scripted paths (docs/paper-notes.md,
    # "Container mass"): every pool scenario of the cases starts within the chart's radius for its mass.
    from robocrane.env import CraneLiftEnv

    crane = robocrane.copma510()
    for case in (1, 2, 3, 4):
        env = CraneLiftEnv(case=case)
        tip = crane.position(env.pool.q_start)
        radius = np.hypot(tip[:, 0], tip[:, 1])
        limit = crane.load_chart.max_radius(env.world.site.container_mass)
        assert limit == 16.0 and radius.max() < limit - 1.0, (case, radius.max())
        assert np.all(crane.load_chart.utilization(env.world.site.container_mass, radius) < 0.95)


def test_bad_container_masses(tmp_path: Path) -> None:
    good = (SITES / "case1.toml").read_text()
    old = "mass_kg = 2700.0"
    assert old in good
    for value, shown in (("-1.0", "-1.0"), ("nan", "nan"), ("inf", "inf"), ('"heavy"', "'heavy'")):
        path = tmp_path / "case.toml"
        path.write_text(good.replace(old, f"mass_kg = {value}"))
        with pytest.raises(ModelFileError) as err:
            load_site(path)
        expected = (f"case.toml [container]: mass_kg must be non-negative, got {shown}" if value == "-1.0" else
                    f"case.toml [container]: mass_kg must be a finite number, got {shown}")
        assert str(err.value) == expected
    path.write_text(good.replace(old, ""))
    with pytest.raises(ModelFileError, match=r"case.toml \[container\]: mass_kg must be a finite number, got None"):
        load_site(path)


def test_builtin_site_rejects_unknown_cases() -> None:
    with pytest.raises(InvalidInputError, match="case must be one of 1, 2, 3, 4"):
        builtin_site(5)


def test_malformed_site_files(tmp_path: Path) -> None:
    good = (SITES / "case1.toml").read_text()
    cases = {
        "missing": None,
        "not toml": "name = [",
        "storey letter": good.replace('"8X..X.",', '"8X..Q.",'),
        "no workspace": good.replace("[workspace]", "[elsewhere]"),
        "bad size": good.replace("size = [6.0, 2.5, 3.0]", "size = [6.0, -2.5, 3.0]", 1),
        "unknown case setup": good.replace("case_setups = [1, 3, 4, 6]", "case_setups = [1, 9]"),
        "misspelt top key": good.replace("case_setups = [1, 3, 4, 6]", "case_setups = [1, 3, 4, 6]\ncase_setup = [1]"),
        "misspelt table key": good.replace("target_jitter = 0.5", "target_jitter = 0.5\ntarget_jiter = 0.1"),
        "misspelt setup key": good.replace("[[setups]]", "[[setups]]\nheading = 3.0", 1),
    }
    messages = {
        "missing": "does not exist", "not toml": "not readable TOML", "storey letter": "use X",
        "no workspace": r"missing \[workspace\]", "bad size": "must be positive",
        "unknown case setup": "names setup 9",
        "misspelt top key": r"misspelt_top_key.toml: unknown key\(s\) case_setup; the keys are name, case,",
        "misspelt table key": r"\[scenarios\]: unknown key\(s\) target_jiter",
        "misspelt setup key": r"setup 1: unknown key\(s\) heading; the keys are id, name, base, pickup, carrier",
    }
    for name, text in cases.items():
        path = tmp_path / f"{name.replace(' ', '_')}.toml"
        if text is not None:
            path.write_text(text)
        with pytest.raises(ModelFileError, match=messages[name]):
            load_site(path)
    path = tmp_path / "ok.toml"
    path.write_text(good)
    assert load_site(path).case_setups == (1, 3, 4, 6)


@pytest.mark.parametrize("path", [None, 123, b"case1.toml", ["case1.toml"]])
def test_a_site_path_must_be_a_path(path: object) -> None:
    with pytest.raises(InvalidInputError, match="site file path must be a str or path-like object"):
        load_site(path)  # type: ignore[arg-type]
