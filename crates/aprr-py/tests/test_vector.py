"""The vector environment: batches, autoreset, and thread-count independence."""

import numpy as np
import pytest

import aprr


def test_batches_have_a_leading_axis_and_fit_the_space():
    env = aprr.VecObjectNavEnv(3, split="val", perception="gt")
    obs, info = env.reset()
    assert obs["rgb"].shape == (3, 160, 120, 3) and obs["object_mask"].shape == (3, 160, 120, 1)
    assert env.observation_space.contains(obs)
    assert list(info["episode"]) == [0, 1, 2]
    obs, reward, terminated, truncated, info = env.step(np.array([1, 2, 3]))
    assert reward.shape == terminated.shape == truncated.shape == (3,)
    assert env.observation_space.contains(obs)


def test_environment_0_of_a_batch_sees_what_a_single_environment_sees():
    vec = aprr.VecObjectNavEnv(2, split="val", perception="sim-detector")
    one = aprr.ObjectNavEnv(split="val", perception="sim-detector")
    a, _ = vec.reset()
    b, _ = one.reset()
    for step in range(10):
        for k in b:
            np.testing.assert_array_equal(a[k][0], b[k], err_msg=f"{k} at step {step}")
        a, *_ = vec.step([1 + step % 3, 1])
        b, *_ = one.step(1 + step % 3)


def test_a_finished_environment_resets_on_the_next_step():
    env = aprr.VecObjectNavEnv(2, split="val", perception=None)
    env.reset()
    _, _, terminated, _, info = env.step([0, 1])
    assert list(terminated) == [True, False]
    assert info["_success"].tolist() == [True, False] and info["episode"][0] == 0
    _, _, terminated, _, info = env.step([1, 1])
    assert not terminated.any()
    assert info["_episode"].tolist() == [True, False]
    assert info["episode"][0] == 2, "environment 0 plays every second episode"


@pytest.mark.parametrize("threads", [1, 2])
def test_threads_do_not_change_the_observations(threads):
    def run(t):
        env = aprr.VecObjectNavEnv(4, split="train", perception="gt", threads=t, seed=3)
        obs, _ = env.reset(seed=3)
        for s in range(8):
            obs, *_ = env.step([1, 2, 1, 3])
        return obs

    a, b = run(threads), run(3)
    for k in a:
        np.testing.assert_array_equal(a[k], b[k], err_msg=k)
