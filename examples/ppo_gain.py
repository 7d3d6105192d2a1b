#!/usr/bin/env python3
"""A small PPO on exozero's "gain" environment with Debian's PyTorch (python3-torch), CleanRL
style: one config holds every hyper-parameter and the seed, every loss term is logged.

The environment is the one `exozero train policies/ablation_our_reward.train.yaml` trains in (same
task set, population, domain randomisation and reward: ours, with the cuff terms; the shipped
configuration's reward is the eq. 37 cost alone, which PPO adds and this environment does not
return), here with
an MLP on the current frame instead of the C++ LSTM + attention on a window of 8. At the end the
policy's mean action and the fixed gains (action 0 = the tuned itsmc) are compared on held-out
episodes: subjects of population seed 1001 (training uses 1000), episode seeds 5000.. .

    PYTHONPATH=build/python /usr/bin/python3 examples/ppo_gain.py [--updates 60] [--envs 2]
"""
import argparse
import dataclasses
import os
import time

import numpy as np
import torch
from torch import nn

import exozero

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))


@dataclasses.dataclass
class Config:
    seed: int = 1
    config: str = os.path.join(ROOT, "policies", "ablation_our_reward.train.yaml")
    envs: int = 2
    steps: int = 150            # per environment per update (1.5 s of a 3 s episode)
    updates: int = 60
    epochs: int = 5
    minibatch: int = 100
    lr: float = 3e-4
    gamma: float = 0.98
    gae_lambda: float = 0.95
    clip: float = 0.2
    ent_coef: float = 0.0
    vf_coef: float = 0.5
    max_grad_norm: float = 0.5
    reward_scale: float = 100.0  # as policies/ablation_our_reward.train.yaml
    init_log_std: float = -1.0
    hidden: int = 64
    eval_episodes: int = 6
    eval_population_seed: int = 1001
    eval_seed: int = 5000


class Normalizer:
    """Running mean and variance of the observations (Welford, batched)."""

    def __init__(self, dim):
        self.n, self.mean, self.m2 = 0, np.zeros(dim), np.zeros(dim)

    def update(self, x):
        for row in np.atleast_2d(x):
            self.n += 1
            d = row - self.mean
            self.mean += d / self.n
            self.m2 += d * (row - self.mean)

    def __call__(self, x):
        std = np.sqrt(self.m2 / max(1, self.n - 1)) + 1e-8 if self.n > 1 else np.ones_like(self.mean)
        return np.clip((x - self.mean) / std, -10, 10)


class Agent(nn.Module):
    def __init__(self, obs_dim, act_dim, hidden, init_log_std):
        super().__init__()
        self.actor = nn.Sequential(nn.Linear(obs_dim, hidden), nn.Tanh(), nn.Linear(hidden, hidden), nn.Tanh(),
                                   nn.Linear(hidden, act_dim))
        self.critic = nn.Sequential(nn.Linear(obs_dim, hidden), nn.Tanh(), nn.Linear(hidden, hidden), nn.Tanh(),
                                    nn.Linear(hidden, 1))
        nn.init.zeros_(self.actor[-1].weight)  # untrained policy: u = 0 = the fixed gains
        nn.init.zeros_(self.actor[-1].bias)
        self.log_std = nn.Parameter(torch.full((act_dim,), init_log_std))

    def dist(self, obs):
        return torch.distributions.Normal(self.actor(obs), self.log_std.exp())

    def value(self, obs):
        return self.critic(obs).squeeze(-1)


def evaluate(cfg, agent, norm, use_policy):
    env = exozero.make("gain", config=cfg.config, population_seed=cfg.eval_population_seed)
    js, ises = [], []
    for i in range(cfg.eval_episodes):
        obs, _ = env.reset(options={"episode_seed": cfg.eval_seed + i})
        while True:
            if use_policy:
                with torch.no_grad():
                    a = agent.actor(torch.as_tensor(norm(obs), dtype=torch.float32)).numpy().astype(np.float64)
            else:
                a = np.zeros(env.action_space.shape)
            obs, _, term, trunc, info = env.step(a)
            if term or trunc:
                js.append(info["episode"]["J"])
                ises.append(info["episode"]["ISE"])
                break
    return np.array(js), np.array(ises)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    for f in dataclasses.fields(Config):
        ap.add_argument("--" + f.name.replace("_", "-"), type=type(f.default), default=f.default)
    cfg = Config(**{k.replace("-", "_"): v for k, v in vars(ap.parse_args()).items()})
    torch.manual_seed(cfg.seed)
    torch.set_num_threads(1)
    rng = np.random.default_rng(cfg.seed)
    envs = exozero.make_vec("gain", cfg.envs, config=cfg.config)
    od, ad = envs.single_observation_space.shape[0], envs.single_action_space.shape[0]
    agent = Agent(od, ad, cfg.hidden, cfg.init_log_std)
    opt = torch.optim.Adam(agent.parameters(), lr=cfg.lr, eps=1e-5)
    norm = Normalizer(od)
    obs, _ = envs.reset(seed=cfg.seed)
    norm.update(obs)
    t0 = time.time()
    episodes = []
    print(f"PPO on exozero gain env: {cfg.envs} worlds, {cfg.steps} steps each per update, {cfg.updates} updates")
    print("update  samples  wall[s]  episodes  mean_J      approx_kl  clipfrac  entropy  v_loss    expl_var")
    for update in range(cfg.updates):
        buf_o = np.zeros((cfg.steps, cfg.envs, od), np.float32)
        buf_a = np.zeros((cfg.steps, cfg.envs, ad), np.float32)
        buf_lp = np.zeros((cfg.steps, cfg.envs), np.float32)
        buf_r = np.zeros((cfg.steps, cfg.envs), np.float32)
        buf_v = np.zeros((cfg.steps + 1, cfg.envs), np.float32)
        buf_done = np.zeros((cfg.steps, cfg.envs), np.float32)   # terminated: no bootstrap
        buf_cut = np.zeros((cfg.steps, cfg.envs), np.float32)    # episode boundary (either kind)
        buf_boot = np.zeros((cfg.steps, cfg.envs), np.float32)   # V(final obs) of truncated episodes
        for k in range(cfg.steps):
            o = torch.as_tensor(norm(obs), dtype=torch.float32)
            with torch.no_grad():
                d = agent.dist(o)
                a = d.sample()
                buf_lp[k] = d.log_prob(a).sum(-1).numpy()
                buf_v[k] = agent.value(o).numpy()
            buf_o[k], buf_a[k] = o.numpy(), a.numpy()
            obs, r, term, trunc, info = envs.step(a.numpy().astype(np.float64))
            norm.update(obs)
            buf_r[k] = r * cfg.reward_scale
            buf_done[k] = term
            buf_cut[k] = term | trunc
            if info:
                for i, e in enumerate(info["episode"]):
                    if e:
                        episodes.append(e["J"])
                        if trunc[i] and not term[i]:
                            fo = torch.as_tensor(norm(info["final_observation"][i]), dtype=torch.float32)
                            with torch.no_grad():
                                buf_boot[k, i] = agent.value(fo).item()
        with torch.no_grad():
            buf_v[cfg.steps] = agent.value(torch.as_tensor(norm(obs), dtype=torch.float32)).numpy()
        # GAE; at a truncation the return bootstraps with V(final observation).
        adv = np.zeros((cfg.steps, cfg.envs), np.float32)
        last = np.zeros(cfg.envs, np.float32)
        for k in reversed(range(cfg.steps)):
            next_v = np.where(buf_cut[k] > 0, buf_boot[k] * (1 - buf_done[k]), buf_v[k + 1])
            delta = buf_r[k] + cfg.gamma * next_v - buf_v[k]
            last = delta + cfg.gamma * cfg.gae_lambda * (1 - buf_cut[k]) * last
            adv[k] = last
        ret = adv + buf_v[:-1]
        b_o, b_a = torch.as_tensor(buf_o.reshape(-1, od)), torch.as_tensor(buf_a.reshape(-1, ad))
        b_lp, b_adv, b_ret = (torch.as_tensor(x.reshape(-1)) for x in (buf_lp, adv, ret))
        b_v = torch.as_tensor(buf_v[:-1].reshape(-1))
        n = b_o.shape[0]
        kls, clips = [], []
        for _ in range(cfg.epochs):
            for idx in np.split(rng.permutation(n), n // cfg.minibatch):
                idx = torch.as_tensor(idx)
                d = agent.dist(b_o[idx])
                lp = d.log_prob(b_a[idx]).sum(-1)
                ratio = (lp - b_lp[idx]).exp()
                mb_adv = (b_adv[idx] - b_adv[idx].mean()) / (b_adv[idx].std() + 1e-8)
                pg_loss = torch.max(-mb_adv * ratio, -mb_adv * ratio.clamp(1 - cfg.clip, 1 + cfg.clip)).mean()
                v_loss = 0.5 * ((agent.value(b_o[idx]) - b_ret[idx]) ** 2).mean()
                entropy = d.entropy().sum(-1).mean()
                loss = pg_loss + cfg.vf_coef * v_loss - cfg.ent_coef * entropy
                opt.zero_grad()
                loss.backward()
                nn.utils.clip_grad_norm_(agent.parameters(), cfg.max_grad_norm)
                opt.step()
                with torch.no_grad():
                    kls.append(((ratio - 1) - (lp - b_lp[idx])).mean().item())
                    clips.append(((ratio - 1).abs() > cfg.clip).float().mean().item())
        var_y = b_ret.var().item()
        expl = float("nan") if var_y == 0 else 1 - (b_ret - b_v).var().item() / var_y
        if update % 5 == 0 or update == cfg.updates - 1:
            mj = np.mean(episodes[-10:]) if episodes else float("nan")
            print(f"{update:6d}  {(update + 1) * n:7d}  {time.time() - t0:7.1f}  {len(episodes):8d}  {mj:<10.4g}  "
                  f"{np.mean(kls):9.4f}  {np.mean(clips):8.3f}  {entropy.item():7.3f}  {v_loss.item():<8.4g}  {expl:8.3f}")
    train_wall = time.time() - t0
    j_fixed, ise_fixed = evaluate(cfg, agent, norm, use_policy=False)
    j_pol, ise_pol = evaluate(cfg, agent, norm, use_policy=True)
    print(f"\ntraining: {cfg.updates} updates, {cfg.updates * cfg.steps * cfg.envs} env steps "
          f"({cfg.updates * cfg.steps * cfg.envs * 0.01:.0f} simulated s), {train_wall:.0f} s wall")
    print(f"held-out ({cfg.eval_episodes} episodes, population seed {cfg.eval_population_seed}, episode seeds "
          f"{cfg.eval_seed}..):")
    print(f"  fixed gains (action 0, the tuned itsmc): mean J {j_fixed.mean():.5g}, mean ISE {ise_fixed.mean():.5g}")
    print(f"  PPO policy (mean action):                mean J {j_pol.mean():.5g}, mean ISE {ise_pol.mean():.5g}")
    print(f"  policy / fixed: J {j_pol.mean() / j_fixed.mean():.3f}, per episode "
          f"{np.array2string(j_pol / j_fixed, precision=3)}")


if __name__ == "__main__":
    main()
