"""The benchmark network of bench/learning/bench_learning.cpp, in PyTorch, for the side-by-side
comparison of bench/ppo_vs_pytorch.sh (never a project dependency).

Same network: LSTM (20 -> 32) over W = 16 frames, attention e_j = w_a'h_j + b_a, softmax over the
window, context = sum_j alpha_j h_j, linear mean head (3 actions) with state-independent
log-std, and a separate critic trunk with a linear value head. Same PPO update: 8192 windows,
10 epochs of shuffled 256-window minibatches, clipped surrogate (eps 0.2), value loss 0.5 MSE
(coef 0.5), Adam (lr 3e-4, eps 1e-5), global-norm clipping 0.5.
Prints key=value lines (times in seconds / microseconds; wall clock and process CPU time).
"""
import math
import sys
import time

import torch
from torch import nn

W, D, H, A = 16, 20, 32, 3
N, EPOCHS, MB = 8192, 10, 256


class Trunk(nn.Module):
    def __init__(self):
        super().__init__()
        self.lstm = nn.LSTM(D, H)  # input W x B x D
        self.att = nn.Linear(H, 1)

    def forward(self, x):
        h, _ = self.lstm(x)                       # W x B x H
        alpha = torch.softmax(self.att(h), dim=0)  # W x B x 1
        return (alpha * h).sum(0)                 # B x H


class ActorCritic(nn.Module):
    def __init__(self):
        super().__init__()
        self.actor, self.critic = Trunk(), Trunk()
        self.mean = nn.Linear(H, A)
        self.log_std = nn.Parameter(torch.zeros(A))
        self.value = nn.Linear(H, 1)

    def forward(self, x):
        return self.mean(self.actor(x)), self.value(self.critic(x)).squeeze(-1)


def ppo_update(net, opt, data):
    obs, u, logp_old, adv, ret = data
    for _ in range(EPOCHS):
        perm = torch.randperm(N)
        for start in range(0, N, MB):
            idx = perm[start:start + MB]
            mean, v = net(obs[:, idx])
            std = net.log_std.exp()
            logp = (-0.5 * ((u[idx] - mean) / std) ** 2 - net.log_std
                    - 0.5 * math.log(2 * math.pi)).sum(-1)
            ratio = (logp - logp_old[idx]).exp()
            a = adv[idx]
            pg = torch.max(-a * ratio, -a * ratio.clamp(0.8, 1.2)).mean()
            vl = 0.5 * ((v - ret[idx]) ** 2).mean()
            loss = pg + 0.5 * vl
            opt.zero_grad(set_to_none=True)
            loss.backward()
            nn.utils.clip_grad_norm_(net.parameters(), 0.5)
            opt.step()


def measure(dtype, threads):
    torch.set_num_threads(threads)
    torch.manual_seed(0)
    net = ActorCritic().to(dtype)
    opt = torch.optim.Adam(net.parameters(), lr=3e-4, eps=1e-5)
    data = (torch.randn(W, N, D, dtype=dtype), torch.randn(N, A, dtype=dtype),
            torch.full((N,), -3.0, dtype=dtype), torch.randn(N, dtype=dtype),
            torch.randn(N, dtype=dtype))
    # inference: one decision (actor only), no autograd
    x = torch.randn(W, 1, D, dtype=dtype)
    with torch.inference_mode():
        for _ in range(200):
            net.mean(net.actor(x))
        reps = 3000
        t0, c0 = time.perf_counter(), time.process_time()
        for _ in range(reps):
            net.mean(net.actor(x))
        infer_us = (time.perf_counter() - t0) / reps * 1e6
        infer_cpu_us = (time.process_time() - c0) / reps * 1e6
    best, best_cpu = float("inf"), float("inf")
    for _ in range(2):
        t0, c0 = time.perf_counter(), time.process_time()
        ppo_update(net, opt, data)
        best = min(best, time.perf_counter() - t0)
        best_cpu = min(best_cpu, time.process_time() - c0)
    return infer_us, best, infer_cpu_us, best_cpu


def main():
    threads = [int(t) for t in sys.argv[1:]] or [1, 2]
    print(f"torch_version={torch.__version__}")
    for name, dtype in (("fp32", torch.float32), ("fp64", torch.float64)):
        for t in threads:
            infer_us, update_s, infer_cpu_us, update_cpu_s = measure(dtype, t)
            print(f"torch_{name}_threads{t}_inference_us={infer_us:.2f}")
            print(f"torch_{name}_threads{t}_update_s={update_s:.3f}")
            print(f"torch_{name}_threads{t}_inference_cpu_us={infer_cpu_us:.2f}")
            print(f"torch_{name}_threads{t}_update_cpu_s={update_cpu_s:.3f}")
            sys.stdout.flush()


if __name__ == "__main__":
    main()
