"""The authors' published program (fij/floc, "01 csim3d.c" + "02 sim3d_lib.c") against floc
with integrator.program = "fij-floc-2016", from the same start: their initial state is
dumped by a patched copy of their main (in a temporary folder; their code is never part
of floc), floc starts from it (start.positions / start.velocities) and both run the same
number of steps, floc's E(t) compared with theirs at every time they print it. Prints a
TSV of the differences, floc's model as written beside it.

    FLOC_AUTHORS_SRC=/path/to/fij-floc PYTHONPATH=build/ci/python \\
        /usr/bin/python3 tests/authors/compare_authors.py [OUT.tsv]

With `--attribution OUT.tsv`: their program alone, as published and with its z line fixed,
from ordered starts with a 20 ms delay to 500 s (what makes its E fall).

Exit 77 (skipped) without FLOC_AUTHORS_SRC; 1 when the published mode does not agree with
their program to round-off, or the model as written does not differ from it."""
import math
import os
import pathlib
import subprocess
import sys
import tempfile

import numpy as np

import floc

src = os.environ.get("FLOC_AUTHORS_SRC", "")
if not src:
    print("SKIPPED: set FLOC_AUTHORS_SRC to a checkout of github.com/fij/floc")
    sys.exit(77)
src = pathlib.Path(src)

DUMP = r"""
static void floc_dump(const char* path, int n, double* x, double* y, double* z, double* vx,
                      double* vy, double* vz, long updates, double t) {
  FILE* f = fopen(path, "w");
  fprintf(f, "%ld %.17g\n", updates, t);
  for (int i = 0; i < n; ++i)
    fprintf(f, "%.17g %.17g %.17g %.17g %.17g %.17g\n", x[i], y[i], z[i], vx[i], vy[i], vz[i]);
  fclose(f);
}
"""


def build(work: pathlib.Path) -> pathlib.Path:
    main = (src / "01 csim3d.c").read_text()
    main = main.replace('#include "sim3d_lib.c" // include library file',
                        '#include "sim3d_lib.c" // include library file\n' + DUMP)
    loop = "  // loop: drawing, saving and updating the simulation"
    end = "  // write data to stdout at the end of the simulation"
    update = "      UpdateSim_MidpMeth("
    assert loop in main and end in main and update in main, "their main changed: update the patch"
    main = main.replace(loop, '  long floc_updates = 0;\n  floc_dump("start.txt", _N, _X, _Y, _Z, _VX, _VY, _VZ, 0, _ST_NOW);\n' + loop)
    main = main.replace(update, "      ++floc_updates;\n" + update)
    main = main.replace(end, '  floc_dump("end.txt", _N, _X, _Y, _Z, _VX, _VY, _VZ, floc_updates, _ST_NOW);\n' + end)
    (work / "csim3d.c").write_text(main)
    (work / "sim3d_lib.c").write_text((src / "02 sim3d_lib.c").read_text())
    exe = work / "csim3d"
    subprocess.run(["gcc", "csim3d.c", "-O2", "-lm", "-o", str(exe)], cwd=work, check=True,
                   capture_output=True)
    return exe


def read_dump(path: pathlib.Path):
    lines = path.read_text().split("\n")
    updates, t = lines[0].split()
    data = np.array([[float(v) for v in line.split()] for line in lines[1:] if line.strip()])
    return int(updates), float(t), data[:, :3], data[:, 3:]


def efficiency(v: np.ndarray, v0: float) -> float:
    return float(np.linalg.norm(v.sum(axis=0)) / (len(v) * v0))


def case(exe, work, name, seed, start, delay_steps, steps, n=200, box=50.0, cutoff=10.0,
         v0=5.0, dt=1e-3):
    folder = work / name
    folder.mkdir()
    # seed N start L R v0 tau noise warm-up dt lag draw magn max-time draw-interval saves sleep wall
    args = [str(seed), str(n), str(start), repr(box), repr(cutoff), repr(v0), "1.0", "0.0", "0.0",
            repr(dt), str(delay_steps), "0", "1.0", repr(steps * dt - dt / 2), "1", "30", "0", "-1"]
    run = subprocess.run([str(exe)] + args, cwd=folder, capture_output=True, text=True)
    # Their E(t) as they print it (log-spaced times, E to 6 significant digits).
    series = [tuple(map(float, line.split()[:2])) for line in run.stdout.splitlines()
              if line.strip() and not line.startswith("#")]
    _, _, x0, v0s = read_dump(folder / "start.txt")
    updates, t_end, x1, v1 = read_dump(folder / "end.txt")
    rows = {}
    for program in ("fij-floc-2016", "floc"):
        scene = floc.Scene()
        for key, value in [("model.agents", n), ("model.box", box), ("model.cutoff", cutoff),
                           ("model.speed", v0), ("model.delay", delay_steps * dt),
                           ("integrator.dt", dt), ("integrator.program", program),
                           ("run.duration", updates * dt),
                           ("start.positions", x0.tolist()), ("start.velocities", v0s.tolist())]:
            scene.set(key, value)
        sim = floc.Simulation(scene)
        # E along the run at each time they printed, then on to their last update.
        done, worst_e = 0, 0.0
        for t, e in series:
            k = min(int(round(t / dt)), updates)
            if k > done:
                sim.step(k - done)
                done = k
            worst_e = max(worst_e, abs(sim.efficiency() - e))
        sim.step(updates - done)
        d = sim.positions - x1
        d -= box * np.round(d / box)  # nearest image
        rows[program] = (float(np.abs(d).max()), float(np.abs(sim.velocities - v1).max()),
                         abs(sim.efficiency() - efficiency(v1, v0)), worst_e)
    return (name, updates, efficiency(v1, v0)) + rows["fij-floc-2016"] + rows["floc"]


def attribution(out: str) -> int:
    """Their program from ordered starts (no equilibration, xi = 0, 20 ms delay) to 500 s, as
    published and with only its z line fixed (z' = z_m + dt v_z,m): E at 100 and 500 s."""
    import concurrent.futures
    with tempfile.TemporaryDirectory(prefix="floc-authors-") as tmp:
        work = pathlib.Path(tmp)
        exe = build(work)
        lib = (work / "sim3d_lib.c").read_text()
        z_line = "(* z)[i] = (* z_m)[i] + dt * (*   vy_m)[i];"
        assert z_line in lib, "their z line changed: update the patch"
        fixed = work / "fixed"
        fixed.mkdir()
        (fixed / "csim3d.c").write_text((work / "csim3d.c").read_text())
        (fixed / "sim3d_lib.c").write_text(lib.replace(z_line, "(* z)[i] = (* z_m)[i] + dt * (*   vz_m)[i];"))
        fixed_exe = fixed / "csim3d"
        subprocess.run(["gcc", "csim3d.c", "-O2", "-lm", "-o", str(fixed_exe)], cwd=fixed,
                       check=True, capture_output=True)

        def one(variant, program, seed):
            folder = work / f"{variant}-{seed}"
            folder.mkdir()
            args = [str(seed), "200", "1", "50.0", "10.0", "5.0", "1.0", "0.0", "0.0", "0.001",
                    "20", "0", "1.0", "500.0", "1", "30", "0", "-1"]
            run = subprocess.run([str(program)] + args, cwd=folder, capture_output=True, text=True)
            series = [tuple(map(float, line.split()[:2])) for line in run.stdout.splitlines()
                      if line.strip() and not line.startswith("#")]
            at = lambda t: min(series, key=lambda p: abs(p[0] - t))  # noqa: E731
            return variant, seed, at(100)[1], at(500)[1], min(e for _, e in series)

        jobs = [(v, p, s) for v, p in (("as published", exe), ("z line fixed", fixed_exe))
                for s in (1, 2, 3)]
        with concurrent.futures.ThreadPoolExecutor(os.cpu_count()) as pool:
            rows = list(pool.map(lambda j: one(*j), jobs))
    lines = ["program\tseed\tE_100s\tE_500s\tlowest_E"] + [
        f"{v}\t{s}\t{a:.5f}\t{b:.5f}\t{m:.5f}" for v, s, a, b, m in rows]
    print("\n".join(lines))
    pathlib.Path(out).write_text("\n".join(lines) + "\n")
    return 0


def main() -> int:
    if len(sys.argv) > 2 and sys.argv[1] == "--attribution":
        return attribution(sys.argv[2])
    out = sys.argv[1] if len(sys.argv) > 1 else None
    with tempfile.TemporaryDirectory(prefix="floc-authors-") as tmp:
        work = pathlib.Path(tmp)
        exe = build(work)
        results = [
            case(exe, work, "disordered, no delay", 1, 0, 0, 10000),
            case(exe, work, "disordered, 20 ms delay", 2, 0, 20, 10000),
            case(exe, work, "ordered, 20 ms delay", 3, 1, 20, 10000),
        ]
    header = ("case\tsteps\tE_theirs\tpublished_max_dx\tpublished_max_dv\tpublished_dE"
              "\tpublished_max_dE_t\tmodel_max_dx\tmodel_max_dv\tmodel_dE\tmodel_max_dE_t")
    lines = [header] + ["\t".join(f"{v:.3g}" if isinstance(v, float) else str(v) for v in r)
                        for r in results]
    print("\n".join(lines))
    if out:
        pathlib.Path(out).write_text("\n".join(lines) + "\n")
    ok = True
    for r in results:
        if not r[3] < 1e-10:  # round-off grown over 1e4 steps: 3e-14 to 3e-12 measured
            print(f"FAIL: {r[0]}: floc's published mode is {r[3]:.3g} m from their program")
            ok = False
        # E(t) at every time they printed: within their print's precision (6 digits).
        if not r[6] < 1e-6:
            print(f"FAIL: {r[0]}: floc's published E(t) is {r[6]:.3g} from theirs along the run")
            ok = False
        if not r[7] > 1e-3:
            print(f"FAIL: {r[0]}: the model as written is as close to theirs ({r[7]:.3g} m)")
            ok = False
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
