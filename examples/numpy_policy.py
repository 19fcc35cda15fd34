#!/usr/bin/env python3
"""The alvinn environment driven by a policy written in plain numpy.

The policy is linear in the pixels: curvature = w . (frame - mean) / std + b, fitted by ridge
regression (numpy.linalg.solve) on frames the expert drove, with the expert's labels from
info["expert_curvature_per_m"]. It then drives alone and the episode's metrics are printed.

    PYTHONPATH=build/python /usr/bin/python3 examples/numpy_policy.py
"""

import argparse

import numpy as np

import alvinn


class LinearPolicy:
    """curvature [1/m] = w . standardised pixels + b."""

    def __init__(self, frames, labels, ridge=10.0):
        x = frames.reshape(len(frames), -1).astype(np.float64)
        self.mean = x.mean(axis=0)
        self.std = x.std(axis=0) + 1.0
        z = np.hstack([(x - self.mean) / self.std, np.ones((len(x), 1))])
        self.w = np.linalg.solve(z.T @ z + ridge * np.eye(z.shape[1]), z.T @ labels)

    def __call__(self, frame):
        z = (frame.reshape(-1).astype(np.float64) - self.mean) / self.std
        return float(z @ self.w[:-1] + self.w[-1])


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--scenario", default="oval")
    p.add_argument("--length-m", type=float, default=300)
    p.add_argument("--train-episodes", type=int, default=2)
    a = p.parse_args(argv)
    with alvinn.Env(scenario=a.scenario, length_m=a.length_m) as env:
        frames, labels = [], []
        for seed in range(1, a.train_episodes + 1):
            obs, info = env.reset(seed=seed)
            done = False
            while not done:
                frames.append(obs)
                labels.append(info["expert_curvature_per_m"])
                obs, _, terminated, truncated, info = env.step(info["expert_curvature_per_m"])
                done = terminated or truncated
        policy = LinearPolicy(np.stack(frames), np.array(labels))
        print(f"fitted a linear policy on {len(frames)} expert frames")
        obs, info = env.reset(seed=100)
        done, reward = False, 0.0
        while not done:
            obs, r, terminated, truncated, info = env.step(policy(obs))
            reward += r
            done = terminated or truncated
        m = info["episode"]
        print(f"the numpy policy drove {m['distance_m']:.0f} m with {m['interventions']} "
              f"interventions (return {reward:.1f})")
        return m


if __name__ == "__main__":
    main()
