"""A small PPO policy trained with PyTorch on ``aprr.VecObjectNavEnv`` (an example, not the
project's trainer: ``aprr train`` is). Needs ``pip install torch``; not run in CI.

    python crates/aprr-py/examples/ppo_torch.py --envs 8 --updates 50

The policy sees depth and the target mask (down-sampled 4x) and the goal id; the reward is the
success reward plus the decrease of the geodesic distance to the nearest viewpoint, read from
``info["privileged"]`` (reward shaping only: the policy never sees it)."""

import argparse

import numpy as np
import torch
import torch.nn as nn

import aprr


class Policy(nn.Module):
    def __init__(self, objects: int):
        super().__init__()
        self.conv = nn.Sequential(
            nn.Conv2d(2, 16, 5, stride=2), nn.ReLU(), nn.Conv2d(16, 32, 3, stride=2), nn.ReLU(),
            nn.AdaptiveAvgPool2d((4, 3)), nn.Flatten(),
        )
        self.goal = nn.Embedding(objects, 16)
        self.body = nn.Sequential(nn.Linear(32 * 12 + 16, 128), nn.ReLU())
        self.pi, self.v = nn.Linear(128, 4), nn.Linear(128, 1)

    def forward(self, obs):
        depth = torch.as_tensor(obs["depth"][:, ::4, ::4, 0]) / aprr.MAX_DEPTH_M
        mask = torch.as_tensor(obs["object_mask"][:, ::4, ::4, 0], dtype=torch.float32)
        x = self.conv(torch.stack([depth, mask], 1))
        g = self.goal(torch.as_tensor(obs["objectgoal"][:, 0]))
        h = self.body(torch.cat([x, g], 1))
        return torch.distributions.Categorical(logits=self.pi(h)), self.v(h).squeeze(1)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--envs", type=int, default=8)
    p.add_argument("--steps", type=int, default=128, help="rollout steps per update")
    p.add_argument("--updates", type=int, default=50)
    a = p.parse_args()
    env = aprr.VecObjectNavEnv(a.envs, split="train", perception="gt", privileged=True)
    net = Policy(len(aprr.OBJECT_CATEGORIES))
    opt = torch.optim.Adam(net.parameters(), lr=3e-4)
    obs, info = env.reset(seed=0)
    dist = np.full(a.envs, np.nan)
    for update in range(a.updates):
        batch, rewards, dones, values, logps, actions = [], [], [], [], [], []
        for _ in range(a.steps):
            with torch.no_grad():
                d, v = net(obs)
                act = d.sample()
            batch.append(obs)
            actions.append(act)
            values.append(v)
            logps.append(d.log_prob(act))
            obs, r, term, trunc, info = env.step(act.numpy())
            geo = info["privileged"]["geodesic_to_viewpoint"]
            shaped = r + np.nan_to_num(dist - geo)
            dist = np.where(term | trunc, np.nan, geo)
            rewards.append(torch.as_tensor(shaped, dtype=torch.float32))
            dones.append(torch.as_tensor(term | trunc, dtype=torch.float32))
        with torch.no_grad():
            _, last = net(obs)
        adv, gae = [], torch.zeros(a.envs)
        for t in reversed(range(a.steps)):
            nxt = last if t == a.steps - 1 else values[t + 1]
            delta = rewards[t] + 0.99 * nxt * (1 - dones[t]) - values[t]
            gae = delta + 0.99 * 0.95 * (1 - dones[t]) * gae
            adv.insert(0, gae)
        adv, ret = torch.stack(adv), torch.stack(adv) + torch.stack(values)
        stacked = {k: np.concatenate([o[k] for o in batch]) for k in batch[0]}
        d, v = net(stacked)
        ratio = torch.exp(d.log_prob(torch.cat(actions)) - torch.cat(logps))
        flat = adv.flatten()
        flat = (flat - flat.mean()) / (flat.std() + 1e-8)
        pg = -torch.min(ratio * flat, ratio.clamp(0.8, 1.2) * flat).mean()
        loss = pg + 0.5 * (v - ret.flatten()).pow(2).mean() - 0.01 * d.entropy().mean()
        opt.zero_grad()
        loss.backward()
        opt.step()
        print(f"update {update}: return {torch.stack(rewards).sum(0).mean():.3f}, loss {loss.item():.3f}")


if __name__ == "__main__":
    main()
