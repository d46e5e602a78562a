"""What `sim.step()` from Python costs over the C++ step: the paper's N = 200 scene, one step
per call against many steps per call (the same stepping without the per-call cost).
    PYTHONPATH=build/release/python /usr/bin/python3 bench/python_step_bench.py
Compare `build/release/bench/step_bench --benchmark_filter='BM_MidpointStep/N:200/'`."""
import time

import floc

sim = floc.Simulation(floc.Scene.load("paper-n200"))
sim.step(2000)
n = 20000
for _ in range(5):
    t = time.perf_counter()
    for _ in range(n):
        sim.step()
    one = (time.perf_counter() - t) / n
    t = time.perf_counter()
    sim.step(n)
    many = (time.perf_counter() - t) / n
    print(f"sim.step(): {one * 1e6:.2f} us   sim.step({n}): {many * 1e6:.2f} us per step   "
          f"per call: {(one - many) * 1e6:.2f} us")
