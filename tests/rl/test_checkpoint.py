"""Checkpoint round trip, and a clear ModelFileError for every kind of bad file."""

from __future__ import annotations

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from robocrane.errors import ModelFileError  # noqa: E402
from robocrane.rl.checkpoint import load_checkpoint, save_checkpoint  # noqa: E402
from robocrane.rl.config import PPOConfig  # noqa: E402
from robocrane.rl.networks import Policy  # noqa: E402

ENV = {"id": "robocrane/CraneLift-v1", "version": "1"}


@pytest.fixture
def policy(rng):
    torch.manual_seed(0)
    cfg = PPOConfig.default().replace(obs_norm=True, init_log_std=-0.5)
    pol = Policy.new(14, 3, cfg)
    pol.obs_normalizer.update(rng.normal(2.0, 3.0, size=(50, 14)))
    return pol


@pytest.fixture
def saved(tmp_path, policy):
    return save_checkpoint(tmp_path / "run" / "policy.pt", policy, ENV, meta={"case": 2, "seed": 7})


def test_round_trip_restores_actions_config_statistics_and_meta(saved, policy, rng):
    ckpt = load_checkpoint(saved, expected_env=ENV, obs_dim=14, act_dim=3)
    obs = rng.normal(size=(20, 14))
    np.testing.assert_array_equal(ckpt.policy.act(obs), policy.act(obs))
    assert ckpt.policy.config == policy.config
    np.testing.assert_array_equal(ckpt.policy.obs_normalizer.rms.mean, policy.obs_normalizer.rms.mean)
    assert ckpt.meta == {"case": 2, "seed": 7} and ckpt.env == ENV and ckpt.trainer is None


def test_missing_file(tmp_path):
    with pytest.raises(ModelFileError, match="does not exist; train one with `robocrane train"):
        load_checkpoint(tmp_path / "nope.pt")


def test_truncated_file(saved):
    data = saved.read_bytes()
    saved.write_bytes(data[: len(data) // 2])
    with pytest.raises(ModelFileError, match=r"cannot be read \(truncated, corrupted or not a torch file\)"):
        load_checkpoint(saved)


def test_random_bytes(tmp_path, rng):
    path = tmp_path / "junk.pt"
    path.write_bytes(rng.integers(0, 256, 4096, dtype=np.uint8).tobytes())
    with pytest.raises(ModelFileError, match="cannot be read .*: it is not a complete zip archive"):
        load_checkpoint(path)


class Boom:
    def __reduce__(self):
        return (print, ("arbitrary code ran",))


def test_a_pickle_with_code_is_refused_not_run(tmp_path, capsys):
    path = tmp_path / "evil.pt"
    torch.save({"format": "robocrane-ppo-checkpoint", "payload": Boom()}, path)
    with pytest.raises(ModelFileError, match="cannot be read .*: it holds objects other than tensors") as caught:
        load_checkpoint(path)
    assert "weights_only" not in str(caught.value)  # not torch's advice to load it unsafely
    assert "arbitrary code ran" not in capsys.readouterr().out


def test_foreign_torch_file(tmp_path):
    path = tmp_path / "other.pt"
    torch.save({"weights": torch.zeros(3)}, path)
    with pytest.raises(ModelFileError, match="not a robocrane PPO checkpoint"):
        load_checkpoint(path)
    pickle_path = tmp_path / "list.pt"
    torch.save([1, 2, 3], pickle_path)
    with pytest.raises(ModelFileError, match="not a robocrane PPO checkpoint"):
        load_checkpoint(pickle_path)


def test_inconsistent_weights(tmp_path, saved):
    payload = torch.load(saved, weights_only=True)
    payload["model"]["actor.0.weight"] = torch.zeros(64, 10)
    torch.save(payload, tmp_path / "bad.pt")
    with pytest.raises(ModelFileError, match="is inconsistent: .*size mismatch"):
        load_checkpoint(tmp_path / "bad.pt")


def test_a_v1_checkpoint_is_refused_with_the_command_that_retrains_it(tmp_path, policy):
    # issue 15: CraneLift-v2 made each step a motion; a policy trained on v1 poses is refused, and the message
    # gives the command that retrains it on the installed environment
    from robocrane.rl.runs import env_identity

    assert env_identity() == {"id": "robocrane/CraneLift-v2", "version": "2"}
    path = save_checkpoint(tmp_path / "v1.pt", policy, {"id": "robocrane/CraneLift-v1", "version": "1"},
                           meta={"case": 3, "seed": 1, "preset": "default", "global_step": 500_000})
    with pytest.raises(ModelFileError, match=r"trained on environment id 'robocrane/CraneLift-v1', this robocrane has "
                                             r"'robocrane/CraneLift-v2'; retrain it with `robocrane train --case 3 "
                                             r"--steps 500000 --preset default --seed 1 -o runs/case3`"):
        load_checkpoint(path, expected_env=env_identity())
    bare = save_checkpoint(tmp_path / "bare.pt", policy, {"id": "robocrane/CraneLift-v1", "version": "1"}, meta={})
    with pytest.raises(ModelFileError, match=r"retrain it with `robocrane train -o runs/retrained`"):
        load_checkpoint(bare, expected_env=env_identity())


def test_mismatched_environment_and_sizes(saved):
    with pytest.raises(ModelFileError, match="trained on environment version '1', this robocrane has '2'; retrain it "
                                             "with `robocrane train --case 2 --seed 7 -o runs/case2`"):
        load_checkpoint(saved, expected_env={**ENV, "version": "2"})
    with pytest.raises(ModelFileError, match="takes observations of length 14, the environment has 12"):
        load_checkpoint(saved, obs_dim=12)


def test_format_version_mismatch(tmp_path, saved):
    payload = torch.load(saved, weights_only=True)
    payload["format_version"] = 99
    torch.save(payload, tmp_path / "v99.pt")
    with pytest.raises(ModelFileError, match="format version 99, this robocrane reads version 1"):
        load_checkpoint(tmp_path / "v99.pt")
