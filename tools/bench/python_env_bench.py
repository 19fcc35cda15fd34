#!/usr/bin/python3
"""Steps/s of the Python environment against the command line (issue 17's benchmark),
driving with the expert's label, so that every step renders the camera as `alvinn collect`
does.

Usage (after tools/build.sh; PYTHONPATH names the build's python folder):
  PYTHONPATH=build/python /usr/bin/python3 tools/bench/python_env_bench.py env [LENGTH_M]
      one Env over an episode of LENGTH_M (20000) metres of the default scenario
  PYTHONPATH=build/python /usr/bin/python3 tools/bench/python_env_bench.py N STEPS
      VectorEnv(N), STEPS vector steps
  PYTHONPATH=build/python /usr/bin/python3 tools/bench/python_env_bench.py compare ALVINN [ROUNDS [LENGTH_M]]
      ROUNDS (3) interleaved rounds of: `ALVINN collect --policy expert --length-m LENGTH_M`
      (5000) and the same at LENGTH_M/5 (the difference of the two is the closed loop's
      per-step rate without process start, scenario preparation and the file's closing),
      then an Env over the same episode (same seed, same steps). Prints each round with the
      load average, then the median ratios. Env.step's overhead is how much slower it steps
      than the command line's loop: collect_rate / env_rate - 1.
  PYTHONPATH=build/python /usr/bin/python3 tools/bench/python_env_bench.py cpu ALVINN
      CPU time per step (user + system) of the Python process, of its worker and of
      `ALVINN collect`, each from a 500 m and a 2,500 m episode (the difference over the
      steps between them, so start-up drops out), with voluntary context switches per step:
      a count that a loaded machine disturbs far less than wall time.
"""
import os
import re
import resource
import statistics
import subprocess
import sys
import tempfile
import time

import alvinn


def one(length):
    """(steps, seconds) of an Env episode of `length` metres, the stepping loop alone."""
    e = alvinn.Env(length_m=length)
    o, i = e.reset(seed=1)
    n = 0
    t = time.perf_counter()
    d = False
    while not d:
        o, r, a, b, i = e.step(i["expert_curvature_per_m"])
        n += 1
        d = a or b
    dt = time.perf_counter() - t
    e.close()
    return n, dt


def vec(length, k, steps):
    import numpy as np
    v = alvinn.VectorEnv(k, length_m=length)
    obs, infos = v.reset(seed=1)
    n = 0
    t = time.perf_counter()
    for _ in range(steps):
        obs, r, term, trunc, infos = v.step(np.asarray(infos["expert_curvature_per_m"]))
        n += k
    dt = time.perf_counter() - t
    v.close()
    return n, dt


def collect(alvinn_cli, length, out):
    """(frames, seconds) of one `alvinn collect` process, start to end."""
    t = time.perf_counter()
    p = subprocess.run([alvinn_cli, "collect", "--policy", "expert", "--length-m", str(length),
                        "--out", out], check=True, capture_output=True, text=True)
    dt = time.perf_counter() - t
    m = re.search(r"(\d+) frames", p.stdout + p.stderr)
    return (int(m.group(1)) if m else -1), dt


def env_cpu(length):
    """(steps, python CPU s, worker CPU s, python switches, worker switches) of an Env episode
    in a child process (so that RUSAGE_CHILDREN of that child is its worker alone)."""
    code = ("import resource, sys; sys.path[:0] = %r; import python_env_bench as b; "
            "n, _ = b.one(%r); s = resource.getrusage(resource.RUSAGE_SELF); "
            "c = resource.getrusage(resource.RUSAGE_CHILDREN); "
            "print(n, s.ru_utime + s.ru_stime, c.ru_utime + c.ru_stime, s.ru_nvcsw, c.ru_nvcsw)"
            % ([os.path.dirname(os.path.abspath(__file__))], length))
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True,
                         text=True).stdout.split()
    return int(out[0]), float(out[1]), float(out[2]), int(out[3]), int(out[4])


def collect_cpu(alvinn_cli, length, out):
    """(frames, CPU s, voluntary switches) of one `alvinn collect` process."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    frames, _ = collect(alvinn_cli, length, out)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (frames, after.ru_utime + after.ru_stime - before.ru_utime - before.ru_stime,
            after.ru_nvcsw - before.ru_nvcsw)


def cpu(alvinn_cli, short=500, long=2500):
    a, b = env_cpu(short), env_cpu(long)
    n = b[0] - a[0]
    print(f"Env: {n} steps: Python {(b[1] - a[1]) / n * 1e6:.1f} us/step, worker "
          f"{(b[2] - a[2]) / n * 1e6:.1f} us/step, together {(b[1] + b[2] - a[1] - a[2]) / n * 1e6:.1f}; "
          f"voluntary switches/step Python {(b[3] - a[3]) / n:.2f}, worker {(b[4] - a[4]) / n:.2f}")
    with tempfile.TemporaryDirectory(prefix="alvinn-env-bench-") as tmp:
        c, d = collect_cpu(alvinn_cli, short, tmp + "/a"), collect_cpu(alvinn_cli, long, tmp + "/b")
    m = d[0] - c[0]
    print(f"collect: {m} steps: {(d[1] - c[1]) / m * 1e6:.1f} us/step; voluntary switches/step "
          f"{(d[2] - c[2]) / m:.2f}; load average {os.getloadavg()[0]:.1f}")


def compare(alvinn_cli, rounds, length):
    rows = []
    with tempfile.TemporaryDirectory(prefix="alvinn-env-bench-") as tmp:
        for k in range(rounds):
            load = os.getloadavg()[0]
            nl, tl = collect(alvinn_cli, length, os.path.join(tmp, f"l{k}"))
            ns, ts = collect(alvinn_cli, length / 5, os.path.join(tmp, f"s{k}"))
            ne, te = one(length)
            whole = nl / tl
            marginal = (nl - ns) / (tl - ts) if tl > ts and nl > ns else float("nan")
            env = ne / te
            rows.append((whole, marginal, env))
            print(f"round {k + 1}: load {load:.1f} to {os.getloadavg()[0]:.1f}; collect {nl} frames "
                  f"in {tl:.2f} s = {whole:.0f} steps/s (per-step rate {marginal:.0f}); "
                  f"Env.step {ne} steps in {te:.2f} s = {env:.0f} steps/s; overhead vs collect "
                  f"{whole / env - 1:+.1%}, vs its per-step rate {marginal / env - 1:+.1%}",
                  flush=True)
    w = statistics.median(r[0] / r[2] for r in rows) - 1
    m = statistics.median(r[1] / r[2] for r in rows) - 1
    print(f"median Env.step overhead: {w:+.1%} against whole collect runs, {m:+.1%} against "
          f"collect's per-step rate ({rounds} rounds, {length:g} m)")


if __name__ == "__main__":
    if sys.argv[1] == "env":
        n, dt = one(float(sys.argv[2]) if len(sys.argv) > 2 else 20000)
        print("Env.step: %d steps in %.2f s = %.0f steps/s" % (n, dt, n / dt))
    elif sys.argv[1] == "cpu":
        cpu(sys.argv[2])
    elif sys.argv[1] == "compare":
        compare(sys.argv[2], int(sys.argv[3]) if len(sys.argv) > 3 else 3,
                float(sys.argv[4]) if len(sys.argv) > 4 else 5000)
    else:
        k = int(sys.argv[1])
        n, dt = vec(100000, k, int(sys.argv[2]))
        print("VectorEnv(%d): %d steps in %.2f s = %.0f steps/s" % (k, n, dt, n / dt))
