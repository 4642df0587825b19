"""`aprr.evaluate`: the built-in Rule* gives the CLI's episodes.jsonl; Python agents run
through the same evaluator; their errors are Python exceptions, never an abort."""

import json
import subprocess

import pytest

import aprr


def _rows(path, drop=("wall_s",)):
    return [{k: v for k, v in json.loads(line).items() if k not in drop} for line in open(path)]


def test_rule_star_from_python_equals_the_cli(tmp_path, aprr_binary, root):
    subprocess.run(
        [str(aprr_binary), "eval", "--agent", "rule", "--split", "val", "--episodes", "5",
         "--threads", "1", "--out", str(tmp_path / "cli")],
        check=True, cwd=root, capture_output=True,
    )
    summary = aprr.evaluate(aprr.agents.RuleStar(), split="val", episodes=5, out=tmp_path / "py")
    assert summary["episodes"] == 5
    assert _rows(tmp_path / "py" / "episodes.jsonl") == _rows(tmp_path / "cli" / "episodes.jsonl")


class Delegating:
    """A Python agent that asks Rule* (from Python) what to do."""

    def __init__(self):
        self.inner = aprr.agents.RuleStar()

    def reset(self):
        self.inner.reset()

    def act(self, observations):
        return self.inner.act(observations)


def test_a_python_agent_runs_through_the_evaluator_and_resumes(tmp_path):
    out = tmp_path / "python"
    aprr.evaluate(Delegating(), split="val", episodes=2, out=out)
    aprr.evaluate(Delegating(), split="val", episodes=3, out=out)
    built_in = aprr.evaluate(aprr.agents.RuleStar(), split="val", episodes=3, out=tmp_path / "b")
    drop = ("wall_s", "end_reason")  # a Python agent gives no stop reason
    assert _rows(out / "episodes.jsonl", drop) == _rows(tmp_path / "b" / "episodes.jsonl", drop)
    assert json.load(open(out / "run.json"))["agent"] == "external:Delegating"
    assert built_in["episodes"] == 3


class Raising:
    def reset(self):
        pass

    def act(self, observations):
        raise KeyError("no such sensor")


class OutOfRange(Raising):
    def act(self, observations):
        return 7


@pytest.mark.parametrize("agent, message", [(Raising(), "no such sensor"), (OutOfRange(), "returned 7")])
def test_agent_errors_raise_and_record_nothing(tmp_path, agent, message):
    with pytest.raises(RuntimeError, match=message):
        aprr.evaluate(agent, split="val", episodes=1, out=tmp_path)
    assert (tmp_path / "episodes.jsonl").read_text() == ""


def test_rl_star_acts_from_python(root):
    agent = aprr.agents.RLStar(str(root / "models" / "rl_star.safetensors"))
    env = aprr.ObjectNavEnv(split="val", perception="gt")
    obs, _ = env.reset()
    agent.reset()
    assert agent.act(obs) in range(4)


def test_aprr_from_python_equals_the_cli(tmp_path, aprr_binary, root):
    checkpoint = str(root / "models" / "aprr_explore.safetensors")
    subprocess.run(
        [str(aprr_binary), "eval", "--agent", "aprr", "--checkpoint", checkpoint, "--split", "val",
         "--episodes", "1", "--threads", "1", "--out", str(tmp_path / "cli")],
        check=True, cwd=root, capture_output=True,
    )
    summary = aprr.evaluate(aprr.agents.APRR(checkpoint), split="val", episodes=1, out=tmp_path / "py")
    assert summary["episodes"] == 1
    assert _rows(tmp_path / "py" / "episodes.jsonl") == _rows(tmp_path / "cli" / "episodes.jsonl")
    agent = aprr.agents.APRR(checkpoint)
    env = aprr.ObjectNavEnv(split="val", perception="gt")
    obs, _ = env.reset()
    agent.reset()
    assert agent.act(obs) in range(4)


def test_missing_checkpoint_and_bad_requests_are_value_errors(tmp_path):
    with pytest.raises(ValueError, match="does not exist"):
        aprr.agents.RLStar("/no/such.safetensors")
    with pytest.raises(ValueError, match="shipped APRR"):
        aprr.agents.APRR("/no/such.safetensors")
    with pytest.raises(ValueError, match="needs a number"):
        aprr.evaluate(aprr.agents.RuleStar(), split="train", out=tmp_path)
    with pytest.raises(ValueError, match="perception"):
        aprr.evaluate(aprr.agents.RuleStar(), perception="none", out=tmp_path)
