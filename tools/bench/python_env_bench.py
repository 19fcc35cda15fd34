#!/usr/bin/python3
"""Steps/s of the Python environment (issue 17's benchmark), driving with the expert's label.

Usage (after tools/build.sh; PYTHONPATH names the build's python folder):
  PYTHONPATH=build/python /usr/bin/python3 tools/bench/python_env_bench.py env
      one Env over a 20 km episode of the default scenario (compare: `alvinn collect
      --policy expert --length-m 20000`, which renders the camera too)
  PYTHONPATH=build/python /usr/bin/python3 tools/bench/python_env_bench.py N STEPS
      VectorEnv(N), STEPS vector steps
"""
import sys, time
import alvinn
def one(length):
    e = alvinn.Env(length_m=length)
    o, i = e.reset(seed=1)
    n = 0; t = time.time(); d = False
    while not d:
        o, r, a, b, i = e.step(i["expert_curvature_per_m"]); n += 1; d = a or b
    dt = time.time() - t
    e.close()
    return n, dt
def vec(length, k):
    v = alvinn.VectorEnv(k, length_m=length)
    obs, infos = v.reset(seed=1)
    import numpy as np
    n = 0; t = time.time()
    for _ in range(int(sys.argv[2])):
        acts = np.array([inf["expert_curvature_per_m"] for inf in infos]) if isinstance(infos, list) else infos["expert_curvature_per_m"]
        obs, r, term, trunc, infos = v.step(acts); n += k
    dt = time.time() - t
    v.close()
    return n, dt
if sys.argv[1] == "env":
    n, dt = one(20000); print("Env.step: %d steps in %.2f s = %.0f steps/s" % (n, dt, n / dt))
else:
    k = int(sys.argv[1]); n, dt = vec(100000, k); print("VectorEnv(%d): %d steps in %.2f s = %.0f steps/s" % (k, n, dt, n / dt))
