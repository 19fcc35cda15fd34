#!/usr/bin/env python3
"""DAgger in Python with alvinn (Ross, Gordon & Bagnell, 2011).

The environment's info carries the scripted expert's label for every state the car visits,
whoever drives, so no second simulator is needed: iteration 0 lets the expert drive
(behaviour cloning), each later iteration lets the latest network drive, labels what it saw
with the expert, aggregates everything in numpy and retrains with alvinn.train (the
command line's trainer). Each iteration's network is then evaluated with beta = 0 on
evaluation seeds the training never saw.

    PYTHONPATH=build/python /usr/bin/python3 examples/dagger.py --out /tmp/dagger-py

prints interventions per km per iteration and writes OUT/results.json. With the defaults
(oval, 3 DAgger iterations after BC, 500 m training rollouts, a CNN trained 6 epochs, one
600 m evaluation episode, seed 1001) it printed, 2026-12-22, 2-core AMD EPYC, avx512 kernels:
BC (iteration 0, 428 labels) 22 interventions (36.6 per km); DAgger iterations 1, 2 and 3
(838, 1259, 1674 labels) 0 interventions. tests/python/test_examples.py holds it to "BC has
at least 5 interventions and the last iteration at most a third of BC's" (other kernel
backends sum in other orders and may differ in the last bits).
"""

import argparse
import json
import os
import sys

import numpy as np

import alvinn

CHUNK_STEPS = 100  # steps per episode file of the aggregate (10 s at 10 Hz)


def rollout(env, seed, model=None, beta=1.0, rng=None):
    """One episode: the expert drives with probability beta each step, else the model.
    Returns (frames, expert labels, the episode's metrics)."""
    obs, info = env.reset(seed=seed)
    frames, labels = [], []
    while True:
        frames.append(obs)
        labels.append(info["expert_curvature_per_m"])
        if model is None or (beta > 0 and rng.random() < beta):
            action = info["expert_curvature_per_m"]
        else:
            action = float(model.predict(obs).curvature_per_m)
        obs, _, terminated, truncated, info = env.step(action)
        if terminated or truncated:
            return np.stack(frames), np.array(labels), info["episode"]


def evaluate(env, model, seeds):
    """Interventions per km and autonomy of `model` driving alone (beta = 0) over `seeds`."""
    km = interventions = elapsed = 0.0
    for s in seeds:
        _, _, m = rollout(env, s, model, beta=0.0)
        km += m["distance_m"] / 1000.0
        interventions += m["interventions"]
        elapsed += m["elapsed_s"]
    return {"km": km, "interventions": int(interventions),
            "interventions_per_km": interventions / km if km > 0 else 0.0,
            "autonomy_pct": (1.0 - interventions * 6.0 / elapsed) * 100.0 if elapsed else 0.0}


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", required=True, help="folder for datasets, models, results.json")
    p.add_argument("--scenario", default="oval")
    p.add_argument("--iterations", type=int, default=3, help="after the BC iteration 0")
    p.add_argument("--length-m", type=float, default=500, help="[m] per training episode")
    p.add_argument("--eval-length-m", type=float, default=600, help="[m] per evaluation episode")
    p.add_argument("--eval-episodes", type=int, default=1)
    p.add_argument("--arch", default="cnn")
    p.add_argument("--epochs", type=int, default=6)
    p.add_argument("--seed", type=int, default=1)
    a = p.parse_args(argv)
    os.makedirs(a.out, exist_ok=True)

    train_env = alvinn.Env(scenario=a.scenario, length_m=a.length_m)
    eval_env = alvinn.Env(scenario=a.scenario, length_m=a.eval_length_m)
    eval_seeds = [1000 + a.seed + i for i in range(a.eval_episodes)]
    rng = np.random.default_rng(a.seed)
    all_frames, all_labels, rows = [], [], []
    model = None
    try:
        for it in range(a.iterations + 1):
            # Indicator beta: the expert drives iteration 0 alone, the learner every later one.
            beta = 1.0 if it == 0 else 0.0
            frames, labels, m = rollout(train_env, a.seed + it, model, beta, rng)
            all_frames.append(frames)
            all_labels.append(labels)
            # The aggregate, in numpy, written as one dataset for the trainer, in pieces of
            # 10 s: the trainer holds whole episodes out for validation, so it needs several.
            data_dir = os.path.join(a.out, f"data_{it}")
            frames, labels = np.concatenate(all_frames), np.concatenate(all_labels)
            for start in range(0, len(frames), CHUNK_STEPS):
                alvinn.write_episode(data_dir, frames[start:start + CHUNK_STEPS],
                                     labels[start:start + CHUNK_STEPS], scenario=a.scenario,
                                     seed=start, dagger_iteration=it, beta=beta)
            path = alvinn.train([data_dir], arch=a.arch, epochs=a.epochs, seed=a.seed,
                                out=os.path.join(a.out, f"model_{it}.alv"))
            model = alvinn.Model.load(path)
            result = evaluate(eval_env, model, eval_seeds)
            result.update({"iteration": it, "beta": beta, "labels": int(sum(map(len, all_labels))),
                           "rollout_interventions": int(m["interventions"]), "model": path})
            rows.append(result)
            print(f"iteration {it}: beta {beta:.1f}, {result['labels']:5d} labels, "
                  f"learner's rollout {m['interventions']} interventions; evaluation "
                  f"{result['km']:.2f} km, {result['interventions']} interventions, "
                  f"{result['interventions_per_km']:.2f}/km, autonomy {result['autonomy_pct']:.1f} %",
                  flush=True)
    finally:
        train_env.close()
        eval_env.close()
    with open(os.path.join(a.out, "results.json"), "w") as f:
        json.dump({"scenario": a.scenario, "eval_seeds": eval_seeds, "iterations": rows}, f,
                  indent=2)
    return rows


if __name__ == "__main__":
    main()
    sys.exit(0)
