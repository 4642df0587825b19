"""The asynchronous vector environment: per-environment determinism whatever the timing, the
same observations as the synchronous one, and errors for ids it cannot take."""

import numpy as np
import pytest

import aprr


def policy(env_id, step):
    """A fixed action per environment and step (no STOP), so runs can be compared."""
    return 1 + (3 * env_id + step) % 3


def rollouts(env, steps):
    """Each environment's first `steps` observations (rgb, gps, object mask), in its own
    order: batches are drawn until every environment has them (a slow reset keeps one
    environment out of many batches while the others step)."""
    seen = {i: [] for i in range(env.num_envs)}
    count = {i: 0 for i in range(env.num_envs)}
    obs, info = env.reset(seed=5)
    for _ in range(1000):
        if min(len(s) for s in seen.values()) >= steps:
            return seen
        ids = info["env_id"]
        for row, i in enumerate(ids):
            seen[i].append((obs["rgb"][row].copy(), obs["gps"][row].copy(),
                            obs["object_mask"][row].copy()))
        actions = [policy(i, count[i]) for i in ids]
        for i in ids:
            count[i] += 1
        obs, _, _, _, info = env.step(actions, ids)
    raise AssertionError(f"an environment was starved: {[len(s) for s in seen.values()]}")


def test_each_environment_sees_what_the_synchronous_one_sees_whatever_the_batches():
    sync = aprr.VecObjectNavEnv(4, split="train", perception="gt", seed=5)
    obs, _ = sync.reset(seed=5)
    expected = {i: [] for i in range(4)}
    for step in range(6):
        for i in range(4):
            expected[i].append((obs["rgb"][i], obs["gps"][i], obs["object_mask"][i]))
        obs, *_ = sync.step([policy(i, step) for i in range(4)])
    for batch, threads in [(2, 2), (1, 3), (4, 1)]:
        env = aprr.AsyncVecObjectNavEnv(4, batch_size=batch, split="train", perception="gt",
                                        seed=5, threads=threads)
        seen = rollouts(env, 6)
        for i in range(4):
            for step in range(6):
                for a, b in zip(seen[i][step], expected[i][step]):
                    np.testing.assert_array_equal(a, b, err_msg=f"env {i} step {step} batch {batch}")


def test_recv_returns_batch_size_rows_with_their_ids_and_fits_the_space():
    env = aprr.AsyncVecObjectNavEnv(6, batch_size=3, split="val", perception="sim-detector")
    obs, info = env.reset()
    assert obs["rgb"].shape == (3, 160, 120, 3)
    assert env.observation_space.contains(obs)
    ids = info["env_id"]
    assert len(set(ids.tolist())) == 3 and all(0 <= i < 6 for i in ids)
    assert set(info["episode"].tolist()) == set(ids.tolist()), "env i plays val position i first"
    env.send([1, 1, 1], ids)
    obs, reward, terminated, truncated, info = env.recv()
    assert reward.shape == terminated.shape == truncated.shape == (3,)


def test_a_stop_ends_the_episode_and_the_next_send_resets_it():
    env = aprr.AsyncVecObjectNavEnv(1, split="val", perception=None)
    _, info = env.reset()
    assert info["episode"][0] == 0
    _, _, terminated, _, info = env.step([0], [0])
    assert terminated[0] and info["_success"][0] and info["env_id"][0] == 0
    _, _, terminated, _, info = env.step([1], [0])
    assert not terminated[0] and info["episode"][0] == 1, "the next position of the list"


def test_ids_it_cannot_take_are_value_errors():
    env = aprr.AsyncVecObjectNavEnv(4, batch_size=2, split="val", perception=None)
    _, info = env.reset()
    ids = info["env_id"]
    others = [i for i in range(4) if i not in ids.tolist()]
    with pytest.raises(ValueError, match="still stepping"):
        env.send([1], [others[0]])
    with pytest.raises(ValueError, match="out of range"):
        env.send([1], [7])
    with pytest.raises(ValueError, match="still stepping"):
        env.send([1, 1], [ids[0], ids[0]])
    with pytest.raises(ValueError, match="one per environment"):
        env.send([1, 1, 1], ids)
    with pytest.raises(ValueError, match="not an action"):
        env.send([1, 9], ids)
    env.send([1, 1], ids)
    env.recv()
    env.recv()
    with pytest.raises(ValueError, match="fewer than batch_size"):
        env.recv()


def test_a_batch_larger_than_the_environments_is_refused():
    with pytest.raises(ValueError, match="batch_size: 5 is out of range"):
        aprr.AsyncVecObjectNavEnv(4, batch_size=5, split="val")
