"""The single environment: Gymnasium's checker, the spaces, determinism, errors."""

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import aprr


@pytest.mark.parametrize("perception", ["gt", "sim-detector", None])
def test_check_env_passes(perception):
    check_env(aprr.ObjectNavEnv(split="train", perception=perception), skip_render_check=True)


def test_registered_with_gymnasium():
    env = gymnasium.make("aprr/ObjectNav-v0", split="val", perception="gt")
    obs, info = env.reset()
    assert info["episode"] == 0
    assert env.observation_space.contains(obs)
    assert obs["rgb"].shape == (160, 120, 3) and obs["depth"].shape == (160, 120, 1)


def _rollout(env, actions, seed):
    obs, _ = env.reset(seed=seed)
    frames = [obs]
    for a in actions:
        obs, _, terminated, truncated, _ = env.step(a)
        frames.append(obs)
        if terminated or truncated:
            break
    return frames


def test_the_same_seed_gives_the_same_observation_arrays():
    actions = [1, 1, 2, 1, 3, 1, 1, 2, 2, 1] * 3
    a = _rollout(aprr.ObjectNavEnv(perception="sim-detector", seed=5), actions, seed=5)
    b = _rollout(aprr.ObjectNavEnv(perception="sim-detector", seed=0), actions, seed=5)
    assert len(a) == len(b) == len(actions) + 1
    for x, y in zip(a, b):
        assert x.keys() == y.keys()
        for k in x:
            np.testing.assert_array_equal(x[k], y[k], err_msg=k)
    c = _rollout(aprr.ObjectNavEnv(perception="sim-detector"), actions, seed=6)
    assert not np.array_equal(a[0]["rgb"], c[0]["rgb"]), "another seed, another episode"


def test_without_colour_only_the_rgb_frames_change():
    actions = [1, 1, 2, 1, 3, 1, 1, 2, 2, 1] * 2
    a = _rollout(aprr.ObjectNavEnv(perception="sim-detector", seed=3), actions, seed=3)
    b = _rollout(aprr.ObjectNavEnv(perception="sim-detector", seed=3, rgb=False), actions, seed=3)
    assert len(a) == len(b)
    for x, y in zip(a, b):
        assert x.keys() == y.keys() and x["rgb"].shape == y["rgb"].shape
        assert x["rgb"].any() and not y["rgb"].any()
        for k in x:
            if k != "rgb":
                np.testing.assert_array_equal(x[k], y[k], err_msg=k)
    with pytest.raises(ValueError, match="needs rgb=True"):
        aprr.ObjectNavEnv(rgb=False, render_mode="rgb_array")
    vec = aprr.VecObjectNavEnv(2, perception="gt", rgb=False)
    obs, _ = vec.reset(seed=1)
    assert obs["rgb"].shape == (2, 160, 120, 3) and not obs["rgb"].any()


def test_stop_ends_the_episode_with_its_metrics():
    env = aprr.ObjectNavEnv(split="val", perception="gt")
    env.reset()
    obs, reward, terminated, truncated, info = env.step(0)
    assert terminated and not truncated
    assert reward == 0.0 and info["success"] is False and info["episode"] == 0
    assert {"oriented_success", "dtg", "dtg_geo", "pic", "spl"} <= info.keys()
    assert "privileged" not in info
    with pytest.raises(ValueError, match="call reset"):
        env.step(1)


def test_privileged_values_only_when_asked_for():
    env = aprr.ObjectNavEnv(split="val", perception="gt", privileged=True)
    env.reset()
    _, _, _, _, info = env.step(1)
    assert info["privileged"]["geodesic_to_viewpoint"] > 0


def test_episode_option_plays_that_episode():
    env = aprr.ObjectNavEnv(split="val")
    _, info = env.reset(options={"episode": 17})
    assert info["episode"] == 17
    with pytest.raises(ValueError, match="out of range"):
        env.reset(options={"episode": 400})


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"split": "test"}, "is not a split"),
        ({"perception": "lidar"}, "is not a perception mode"),
        ({"resolution": (0, 120)}, "camera.height"),
        ({"episodes_file": "/no/such/file.json"}, "no/such/file.json"),
    ],
)
def test_bad_arguments_raise_with_the_rust_message(kwargs, message):
    with pytest.raises((ValueError, RuntimeError), match=message):
        aprr.ObjectNavEnv(**kwargs)


@pytest.mark.parametrize("action, message", [([1, 2], "2 given for 1"), (4, "is not an action"), (-1, "is not an action")])
def test_bad_actions_raise_with_the_rust_message(action, message):
    env = aprr.ObjectNavEnv()
    env.reset()
    with pytest.raises(ValueError, match=message):
        env.step(action)
