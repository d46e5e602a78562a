"""`import floc`: scenes, errors, bit identity with `floc run`, arrays, frames equal to
`floc snapshot`, movies, trajectories, checkpoints, Ctrl-C and the jobs. Run by ctest
(Python.Module) with PYTHONPATH at the build tree's python/ and FLOC_EXE its floc."""

import json
import os
import shutil
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

import floc

FLOC = os.environ["FLOC_EXE"]

# A small disordered scene with an event: fast, and every path of the stepping is taken.
SMALL = textwrap.dedent("""\
    [model]
    agents = 40
    box = 20.0
    [integrator]
    dt = 0.01
    [run]
    duration = 6.0
    [render]
    width = 320
    height = 180
    trail = 0.3
    frames = 12
    [output]
    movie = ""

    [[events]]
    t = 2.5
    set = { "model.noise" = 40, "render.trail" = 0.2 }
    """)


def small_scene(tmp_path, text=SMALL):
    path = tmp_path / "small.toml"
    path.write_text(text)
    return floc.Scene.load(str(path))


def floc_cli(*args, check=True):
    return subprocess.run([FLOC, *args], capture_output=True, text=True, check=check)


# --- scenes ---------------------------------------------------------------------------------

def test_a_shipped_scene_loads_by_name():
    scene = floc.Scene.load("fig2")
    assert scene.name == "fig2"
    assert scene.get("model.agents") == 200
    assert scene["integrator.dt"] == 0.005


def test_set_validates_as_the_command_line_does():
    scene = floc.Scene()
    scene.set("model.noise", 50).set("camera.preset", "top")
    assert scene.get("model.noise") == 50.0
    assert scene.get("camera.elevation") == 90.0  # what the preset set
    with pytest.raises(floc.SceneError, match="sets camera.azimuth and camera.elevation"):
        scene.get("camera.preset")
    with pytest.raises(floc.SceneError) as error:
        scene.set("model.noise", -1)
    assert isinstance(error.value, ValueError)
    cli = floc_cli("scene", "fig2", "--set", "model.noise=-1", check=False)
    assert cli.returncode == 2
    # The same message after the origin ("--set" there, "Scene.set" here).
    assert str(error.value).split(": ", 1)[1] in cli.stderr
    with pytest.raises(floc.SceneError, match="did you mean 'model.noise'"):
        scene.set("model.noies", 1)
    with pytest.raises(TypeError, match="not dict"):
        scene.set("model.noise", {"a": 1})


def test_keys_and_their_documentation():
    keys = floc.Scene.keys()
    assert "model.noise" in keys and "camera.azimuth" in keys
    assert "model.noise" in floc.live_keys()
    assert "(live)" in floc.Scene.describe("model.noise")
    assert "model.noise" in floc.Scene.__doc__


def test_toml_round_trip(tmp_path):
    scene = small_scene(tmp_path)
    again = floc.Scene.from_toml(scene.toml())
    assert again.toml() == scene.toml()


# --- simulations ----------------------------------------------------------------------------

def test_the_same_scene_gives_the_bits_of_floc_run(tmp_path):
    scene = small_scene(tmp_path)
    out = tmp_path / "run"
    floc_cli("run", str(tmp_path / "small.toml"), "-o", str(out), "-q")
    sim = floc.Simulation(scene)
    sim.step(3)  # a few single steps, then the rest in stretches
    sim.run(until=6.0)
    assert sim.steps == 600
    ran = floc.Simulation.from_checkpoint(str(out / "checkpoint.floc"))
    assert ran.steps == 600
    assert np.array_equal(sim.positions, ran.positions)
    assert np.array_equal(sim.velocities, ran.velocities)
    assert sim.get("model.noise") == 40.0  # the event took effect
    last_e = float((out / "efficiency.tsv").read_text().split("\n")[-2].split()[1])
    assert abs(sim.efficiency() - last_e) < 1e-6


def test_an_ordered_start_is_equilibrated_as_floc_run_does_it(tmp_path):
    text = SMALL.replace("[run]", "[start]\nstate = \"ordered\"\nequilibration = 3.0\n[run]")
    scene = small_scene(tmp_path, text)
    out = tmp_path / "run"
    floc_cli("run", str(tmp_path / "small.toml"), "-o", str(out), "-q", "--set", "run.duration=3.0")
    sim = floc.Simulation(scene)
    sim.run(until=3.0)
    ran = floc.Simulation.from_checkpoint(str(out / "checkpoint.floc"))
    assert np.array_equal(sim.positions, ran.positions)
    assert sim.efficiency() > 0.9


def test_arrays_in_and_out(tmp_path):
    scene = small_scene(tmp_path)
    sim = floc.Simulation(scene)
    x = sim.positions
    assert x.shape == (40, 3) and x.dtype == np.float64
    x[0] = [1.0, 2.0, 3.0]  # a copy: the simulation is not changed
    assert not np.array_equal(sim.positions[0], [1.0, 2.0, 3.0])
    grid = np.stack(np.meshgrid(*[np.arange(4) * 5.0] * 3), -1).reshape(-1, 3)[:40] + 1.0
    sim.set_positions(grid)
    assert np.array_equal(sim.positions, grid)
    sim.set_positions(grid + 20.0)  # wrapped into the cube
    assert np.allclose(sim.positions, grid)
    v = np.zeros((40, 3))
    v[:, 0] = sim.get("model.speed")
    sim.set_velocities(v)
    assert sim.efficiency() == pytest.approx(1.0)
    assert np.allclose(sim.heading(), [1, 0, 0])
    with pytest.raises(ValueError, match=r"shape \(40, 3\)"):
        sim.set_positions(np.zeros((39, 3)))
    bad = grid.copy()
    bad[7, 1] = np.nan
    with pytest.raises(ValueError, match=r"positions\[7\] is not finite"):
        sim.set_positions(bad)
    with pytest.raises(ValueError, match="n >= 0"):
        sim.step(-1)
    with pytest.raises(ValueError, match="at or after"):
        sim.run(until=-1.0)


def test_live_keys_change_as_events_do(tmp_path):
    sim = floc.Simulation(small_scene(tmp_path))
    sim.set("model.noise", 10)
    assert sim.get("model.noise") == 10.0
    with pytest.raises(floc.SceneError, match="live"):
        sim.set("model.agents", 3)
    sim.step(5)


def test_a_checkpoint_goes_on_bit_for_bit(tmp_path):
    scene = small_scene(tmp_path)
    sim = floc.Simulation(scene)
    sim.run(until=1.0)
    sim.set("model.delay", 0.05)
    path = str(tmp_path / "c.floc")
    sim.save_checkpoint(tmp_path / "c.floc")  # a path-like works as a str
    again = floc.Simulation.from_checkpoint(path)
    assert again.get("model.delay") == 0.05
    sim.run(until=4.0)
    again.run(until=4.0)
    assert np.array_equal(sim.positions, again.positions)
    # start.from reads it as it reads floc run's.
    started = floc.Scene.from_toml(SMALL).set("start.from", path)
    assert np.array_equal(floc.Simulation(started).positions,
                          floc.Simulation.from_checkpoint(path).positions)


def test_a_non_finite_state_is_an_exception(tmp_path):
    sim = floc.Simulation(small_scene(tmp_path))
    v = sim.velocities
    v[3] = [1e300, 0, 0]  # finite, but its square is not
    sim.set_velocities(v)
    with pytest.raises(floc.NonFiniteError):
        sim.step(50)


def test_ctrl_c_raises_keyboard_interrupt_and_leaves_the_simulation_usable(tmp_path):
    # The child says "ready" just before sim.run; a SIGINT that lands before the call starts
    # (a busy machine) interrupts the interpreter instead, the clock has not moved, and the
    # child says "ready" again for another try.
    script = textwrap.dedent("""
        import floc
        sim = floc.Simulation(floc.Scene().set("model.agents", 400))
        while True:
            t0 = sim.time
            try:
                print("ready", flush=True)
                sim.run(until=1e9)
            except KeyboardInterrupt:
                if sim.time == t0:
                    continue
                t, steps = sim.time, sim.steps
                sim.step(10)
                print("interrupted", t > t0, sim.steps == steps + 10, flush=True)
                break
    """)
    child = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True)
    try:
        line = child.stdout.readline().strip()
        while line == "ready":
            child.send_signal(signal.SIGINT)
            line = child.stdout.readline().strip()
        assert line == "interrupted True True"
        assert child.wait(timeout=120) == 0
    finally:
        child.kill()


# --- frames and movies ----------------------------------------------------------------------

def test_a_frame_is_the_frame_floc_snapshot_draws(tmp_path):
    scene = small_scene(tmp_path)
    sim = floc.Simulation(scene)
    sim.run(until=3.0)
    image = floc.Renderer(scene).render(sim)
    assert image.shape == (180, 320, 4) and image.dtype == np.uint8
    ours = tmp_path / "ours.png"
    ours.write_bytes(floc.encode_png(image))
    snap = tmp_path / "snap.png"
    floc_cli("snapshot", str(tmp_path / "small.toml"), "--at", "3", "-o", str(snap), "-q")
    assert floc.compare(str(snap), str(ours))  # identical: no tolerance given
    # A camera key for one frame changes it, and only it.
    turned = floc.Renderer(scene).render(sim, {"camera.azimuth": 100})
    assert not np.array_equal(turned, image)
    assert np.array_equal(floc.Renderer(scene).render(sim), image)


def test_a_frame_coloured_by_a_quantity_is_the_snapshot_too(tmp_path):
    # The neighbourhood quantities and their colour bar come from the one frame builder.
    for colour, colormap in (("neighbours", "magma"), ("order", "cividis")):
        scene = small_scene(tmp_path, SMALL.replace(
            "[render]\n", f'[render]\ncolor = "{colour}"\ncolormap = "{colormap}"\n'
            'theme = "print"\n'))
        sim = floc.Simulation(scene)
        sim.run(until=3.0)
        ours = tmp_path / f"{colour}.png"
        ours.write_bytes(floc.encode_png(floc.Renderer(scene).render(sim)))
        snap = tmp_path / f"{colour}-snap.png"
        floc_cli("snapshot", str(tmp_path / "small.toml"), "--at", "3", "-o", str(snap), "-q")
        assert floc.compare(str(snap), str(ours))


def test_frames_inline(tmp_path):
    sim = floc.Simulation(small_scene(tmp_path))
    png = sim._repr_png_()
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    assert sim.frame((160, 90), camera__preset="top").shape == (90, 160, 4)


def test_a_bad_egl_device_is_an_exception(tmp_path):
    with pytest.raises(ValueError, match="device"):
        floc.Renderer(small_scene(tmp_path), egl_device="99")


def test_a_movie(tmp_path):
    scene = small_scene(tmp_path)
    sim = floc.Simulation(scene)
    path = tmp_path / "m" / "a.mp4"
    with floc.Movie(str(path), scene) as movie:
        for _ in range(10):
            sim.step(5)
            movie.add(sim)
    if shutil.which("ffprobe") is None:
        pytest.skip("ffprobe is not installed (Debian's ffmpeg)")
    probe = subprocess.run(["ffprobe", "-v", "error", "-count_frames", "-show_streams", "-of",
                            "json", str(path)], capture_output=True, text=True, check=True)
    stream = json.loads(probe.stdout)["streams"][0]
    assert stream["codec_name"] == "h264" and int(stream["nb_read_frames"]) == 10
    # A block that raises leaves no movie.
    failed = tmp_path / "m" / "b.mp4"
    with pytest.raises(RuntimeError, match="stop"):
        with floc.Movie(str(failed), scene) as movie:
            movie.add(sim)
            raise RuntimeError("stop")
    assert not failed.exists()
    with pytest.raises(ValueError, match=".mp4"):
        floc.Movie(str(tmp_path / "a.avi"), scene)


# --- trajectories ---------------------------------------------------------------------------

@pytest.mark.parametrize("name", ["t.h5", "t.xyz"])
def test_trajectories_round_trip(tmp_path, name):
    scene = small_scene(tmp_path)
    sim = floc.Simulation(scene)
    path = tmp_path / name
    kept = []
    with floc.TrajectoryWriter(str(path), scene) as traj:
        for _ in range(3):
            sim.step(7)
            traj.write(sim)
            kept.append((sim.steps, sim.positions, sim.velocities))
    states = list(floc.read_trajectory(str(path)))
    assert [s.step for s in states] == [k[0] for k in kept]
    tolerance = 0 if name.endswith(".h5") else 1e-6  # XYZ is text
    for s, (_, x, v) in zip(states, kept):
        assert np.allclose(s.positions, x, rtol=0, atol=tolerance)
        assert np.allclose(s.velocities, v, rtol=0, atol=tolerance)
        assert s.box == 20.0
    with pytest.raises(ValueError, match="shape"):
        with floc.TrajectoryWriter(str(tmp_path / "u.h5"), scene) as traj:
            traj.write_arrays(0, 0.0, np.zeros((3, 3)), np.zeros((3, 3)))


def test_a_broken_trajectory_is_a_value_error(tmp_path):
    path = tmp_path / "bad.xyz"
    path.write_text("3\nnot a header\n")
    with pytest.raises(ValueError):
        list(floc.read_trajectory(str(path)))


# --- the jobs -------------------------------------------------------------------------------

def test_the_jobs_write_what_the_commands_write(tmp_path):
    scene = small_scene(tmp_path)
    result = floc.run(scene, tmp_path / "job", set=["run.duration=3.0"])
    assert result["run"]["status"] == "complete"
    assert os.path.isfile(result["dir"] + "/efficiency.tsv")
    with pytest.raises(floc.JobError) as error:
        floc.run(scene, tmp_path / "job")  # not empty: --force is needed
    assert error.value.code == 2 and "--force" in error.value.message
    png = floc.snapshot(scene, 1.0, tmp_path / "s.png")
    assert floc.compare(png, png)


def test_an_experiment_writes_its_tables(tmp_path):
    result = floc.experiment("encounter", tmp_path / "enc", quick=True,
                             args=["--d", "1", "--phi", "90"])
    assert os.path.isfile(os.path.join(result["dir"], "encounter.tsv"))
    assert any(f.endswith("fig3-encounter.png") for f in result["files"])
    with pytest.raises(floc.JobError) as error:
        floc.experiment("bogus", tmp_path / "x")
    assert error.value.code == 2


# --- what a review found (each once a crash, a hang or a silent no-op) -----------------------

def test_a_long_equilibration_runs_and_ctrl_c_stops_it(tmp_path):
    ordered = (floc.Scene().set("model.agents", 20).set("start.state", "ordered")
               .set("start.equilibration", 2000.0))
    assert floc.Simulation(ordered).efficiency() > 0.99  # it looked for signals on the way
    # The equilibration never ends by itself, so an interrupt after the child was in the call
    # for 0.2 s came from inside it; one that came at once may have landed before the call
    # (a busy machine): the child says "ready" again for another try.
    script = textwrap.dedent("""
        import time, floc
        scene = (floc.Scene().set("model.agents", 400).set("start.state", "ordered")
                 .set("start.equilibration", 1e6))
        while True:
            try:
                print("ready", flush=True)
                began = time.monotonic()
                floc.Simulation(scene)
            except KeyboardInterrupt:
                if time.monotonic() - began > 0.2:
                    print("interrupted", flush=True)
                    break
    """)
    child = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True)
    try:
        line = child.stdout.readline().strip()
        while line == "ready":
            time.sleep(0.3)  # into the equilibration (a wait, not a measurement)
            child.send_signal(signal.SIGINT)
            line = child.stdout.readline().strip()
        assert line == "interrupted"
        assert child.wait(timeout=120) == 0
    finally:
        child.kill()


def test_a_simulation_stepping_in_one_thread_is_refused_to_another():
    import threading
    sim = floc.Simulation(floc.Scene().set("model.agents", 200))
    started = threading.Event()
    errors = []

    def stepper():
        started.set()
        sim.step(200000)

    thread = threading.Thread(target=stepper)
    thread.start()
    started.wait()
    while thread.is_alive():  # each call either waits its turn or is refused cleanly
        try:
            sim.set("model.noise", 1.0)
            sim.step(1)
        except RuntimeError as e:
            errors.append(str(e))
    thread.join()
    assert all("another thread" in e for e in errors)
    sim.step(1)  # usable afterwards


def test_steps_and_times_beyond_what_a_run_can_count_are_refused():
    sim = floc.Simulation(floc.Scene().set("model.agents", 20))
    with pytest.raises(ValueError, match="2\\^62"):
        sim.run(until=1e17)
    sim.step(1)
    with pytest.raises(ValueError, match="2\\^62"):
        sim.step(2**63 - 1)
    assert sim.steps == 1


def test_a_trajectory_takes_only_what_a_reader_reads(tmp_path):
    scene = floc.Scene().set("model.agents", 3)
    x = np.ones((3, 3))
    with floc.TrajectoryWriter(str(tmp_path / "t.xyz"), scene) as traj:
        traj.write_arrays(5, 1.0, x, x)
        with pytest.raises(ValueError, match="not after"):
            traj.write_arrays(3, 0.5, x, x)
        with pytest.raises(ValueError, match="finite"):
            traj.write_arrays(6, float("nan"), x, x)
        with pytest.raises(ValueError, match="step >= 0"):
            traj.write_arrays(-5, 2.0, x, x)
    assert len(list(floc.read_trajectory(str(tmp_path / "t.xyz")))) == 1
    with pytest.raises(ValueError, match="no state"):
        with floc.TrajectoryWriter(str(tmp_path / "empty.h5"), scene):
            pass
    assert not list(tmp_path.glob("empty.h5*"))


def test_errors_name_what_was_wrong(tmp_path):
    scene = floc.Scene().set("model.agents", 20).set("run.duration", 5.0)
    with pytest.raises(floc.JobError) as error:
        floc.snapshot(scene, -1, str(tmp_path / "x.png"))
    assert error.value.message.startswith("floc snapshot: --at")
    assert floc.Scene().set("render.background", np.array([0.1, 0.2, 0.3])).get(
        "render.background") == [0.1, 0.2, 0.3]
    sim = floc.Simulation(scene)
    with pytest.raises(OSError, match="not a regular file"):
        sim.save_checkpoint(str(tmp_path))
    with pytest.raises(ValueError, match="not a regular file"):
        floc.Simulation.from_checkpoint("/dev/zero")
    with pytest.raises(ValueError, match="egl_device"):
        floc.Renderer(scene, egl_device="nope")
    with pytest.raises(ValueError, match="H, W >= 1"):
        floc.encode_png(np.zeros((0, 0, 4), np.uint8))
    with pytest.raises(TypeError, match="None"):
        sim.set_positions(None)
    assert floc.Scene.load("fig2", set="model.agents=5").get("model.agents") == 5


def test_a_frame_at_the_default_step_is_the_snapshot_too(tmp_path):
    # dt = 1e-3: the trail's samples are 8.5 steps apart, off any grid of kept states.
    text = "[model]\nagents = 20\n[run]\nduration = 5.0\n[render]\nwidth = 96\nheight = 64\n"
    (tmp_path / "d.toml").write_text(text)
    scene = floc.Scene.load(str(tmp_path / "d.toml"))
    snap = floc.snapshot(scene, 3.0, str(tmp_path / "s.png"))
    sim = floc.Simulation(scene)
    sim.run(until=3.0)
    (tmp_path / "f.png").write_bytes(floc.encode_png(floc.Renderer(scene).render(sim)))
    assert floc.compare(snap, str(tmp_path / "f.png"))
