"""floc from Python: the Farkas-Wang flocking model, its renderer and trajectories.

    import floc
    scene = floc.Scene.load("fig2")            # a file, or a shipped scene by name
    scene.set("model.agents", 100)             # validated as --set: floc.SceneError
    sim = floc.Simulation(scene)               # the start `floc run` makes
    sim.run(until=10.0)                        # Ctrl-C raises KeyboardInterrupt, sim usable
    sim.positions, sim.efficiency()            # (N, 3) float64, E
    image = floc.Renderer(scene).render(sim)   # (H, W, 4) uint8, the frame `floc snapshot` draws
    with floc.Movie("out/a.mp4", scene) as movie:
        for _ in range(100):
            sim.step(10); movie.add(sim)

The whole API: docs/python.md (installed under share/doc/floc).
"""

import json
import os
import pathlib
import shutil
import signal
import subprocess
from typing import Dict, Iterator, List, Optional, Sequence, Tuple, Union


def _installed_prefix() -> Optional[pathlib.Path]:
    """PREFIX for an installed package (PREFIX/lib/python3.X/dist-packages/floc); None for a
    build tree's (build/<preset>/python/floc)."""
    here = pathlib.Path(__file__).resolve().parent
    if here.parent.name not in ("dist-packages", "site-packages"):
        return None
    lib = here.parent.parent.parent  # .../lib/python3.X/dist-packages -> .../lib
    return lib.parent if lib.name.startswith("lib") else None


def _find_installed_data() -> None:
    # An installed package reads PREFIX/share/floc; a build tree's reads the source tree's
    # (compiled in). The variables win when set.
    prefix = _installed_prefix()
    share = prefix / "share" / "floc" if prefix else None
    if share and (share / "shaders").is_dir():
        os.environ.setdefault("FLOC_SHADER_DIR", str(share / "shaders"))
        os.environ.setdefault("FLOC_ASSET_DIR", str(share / "assets"))
        os.environ.setdefault("FLOC_SCENE_DIR", str(share / "scenes"))


_find_installed_data()

from . import _core  # noqa: E402
from ._core import (  # noqa: E402
    NonFiniteError,
    Renderer,
    SceneError,
    Simulation,
    State,
    describe_keys,
    encode_png,
    live_keys,
)

__version__ = _core.version
__all__ = [
    "Scene", "Simulation", "Renderer", "Movie", "State", "TrajectoryWriter", "SceneError",
    "NonFiniteError", "JobError", "read_trajectory", "describe_keys", "live_keys", "run",
    "render", "snapshot", "compare", "experiment",
]

# --- scenes -------------------------------------------------------------------------------

Scene = _core.Scene
_scene_load = _core.Scene.load


def _load(path: Union[str, os.PathLike], set: Sequence[str] = ()) -> "Scene":
    """Reads a scene file; a name without a folder that is not a file here ("fig2",
    "fig2.toml") is the shipped scene of that name. `set`: "key=value" overrides, as --set."""
    path = os.fspath(path)
    if isinstance(set, str):
        set = [set]
    if not os.path.exists(path) and "/" not in path:
        name = path if path.endswith(".toml") else path + ".toml"
        shipped = os.path.join(_core.shipped_scene_dir(), name)
        if os.path.isfile(shipped):
            path = shipped
    return _scene_load(path, list(set))


Scene.load = staticmethod(_load)
Scene.__getitem__ = lambda self, key: self.get(key)
Scene.__setitem__ = lambda self, key, value: self.set(key, value) and None
Scene.__repr__ = lambda self: f"<floc.Scene {self.name or '(unnamed)'}: N = {self.get('model.agents')}>"


def _scene_describe(key_prefix: str = "", live_only: bool = False) -> str:
    """`floc keys`: the keys starting with key_prefix, each with its default, range and
    meaning; the live keys (those Simulation.set and [[events]] change) marked (live)."""
    return describe_keys(key_prefix, live_only)


Scene.describe = staticmethod(_scene_describe)
Scene.__doc__ = ("A floc scene: every key validated as a scene file is. Its keys, with "
                 "defaults, ranges and meanings:\n\n" + describe_keys())

# --- simulations: frames inline ------------------------------------------------------------

_renderers: Dict[Tuple[int, int], Renderer] = {}


def _frame(self: Simulation, size: Optional[Tuple[int, int]] = None, **set):
    """The frame of the current state as an (H, W, 4) uint8 array, drawn as `floc snapshot`
    draws it (the scene's size, or `size`); `set`: live keys for this frame, with "." written
    "__" (camera__azimuth=30)."""
    scene = self.scene
    key = tuple(size) if size else (scene.get("render.width"), scene.get("render.height"))
    renderer = _renderers.get(key)
    if renderer is None:
        renderer = _renderers[key] = Renderer(scene, key)
    return renderer.render(self, {k.replace("__", "."): v for k, v in set.items()})


def _repr_png_(self: Simulation) -> bytes:
    return encode_png(_frame(self, (640, 360)))


def _show(self: Simulation, size: Tuple[int, int] = (960, 540), **set):
    """Shows the current frame in a notebook (IPython.display); returns the image array."""
    image = _frame(self, size, **set)
    try:
        from IPython.display import Image, display
        display(Image(data=encode_png(image)))
    except ImportError:
        pass
    return image


_from_checkpoint = _core.Simulation.from_checkpoint
_save_checkpoint = _core.Simulation.save_checkpoint
Simulation.from_checkpoint = staticmethod(
    lambda path: _from_checkpoint(os.fspath(path)))
Simulation.save_checkpoint = lambda self, path: _save_checkpoint(self, os.fspath(path))
Simulation.frame = _frame
Simulation.show = _show
Simulation._repr_png_ = _repr_png_
Simulation.__repr__ = lambda self: (f"<floc.Simulation N = {self.agents}, t = {self.time:g} s, "
                                    f"E = {self.efficiency():.4f}>")

# --- movies and trajectories ---------------------------------------------------------------


class Movie:
    """An MP4 movie (H.264, as `floc render` writes it) of frames added one at a time:

        with floc.Movie("out/a.mp4", scene) as movie:
            movie.add(sim)

    The frames are the scene's size; each is drawn with the settings in force in the
    simulation. Nothing is left under the name if the block raises."""

    def __init__(self, path: Union[str, os.PathLike], scene: "Scene", egl_device: str = ""):
        self.path = os.fspath(path)
        self._writer = _core.MovieWriter(self.path, scene, egl_device)

    def add(self, sim: Simulation) -> None:
        self._writer.add(sim)

    @property
    def frames(self) -> int:
        return self._writer.frames

    def close(self) -> str:
        return self._writer.close(True)

    def __enter__(self) -> "Movie":
        return self

    def __exit__(self, kind, value, traceback) -> None:
        if kind is None:
            self._writer.close(True)
        else:
            self._writer.close(False)


def read_trajectory(path: Union[str, os.PathLike], dt: float = 0.0) -> Iterator[State]:
    """The states of a trajectory file (H5MD, extended XYZ, LAMMPS dump; told by content),
    in file order, each with .step, .time, .positions and .velocities ((N, 3) float64) and
    .box. `dt`: seconds per step for files that store only steps."""
    reader = _core.TrajectoryReader(os.fspath(path), dt)
    while True:
        state = reader.next()
        if state is None:
            return
        yield state


class TrajectoryWriter:
    """Writes states to an H5MD (.h5) or extended XYZ (.xyz) file that `floc render --from`
    films, as `output.trajectory` does; written as NAME.part until closed.

        with floc.TrajectoryWriter("out/t.h5", scene) as traj:
            traj.write(sim)                                  # or
            traj.write_arrays(step, time, positions, velocities)"""

    def __init__(self, path: Union[str, os.PathLike], scene: "Scene", compress: bool = True):
        self.path = os.fspath(path)
        self._writer = _core.TrajectoryWriter(self.path, scene, compress)

    def write(self, sim: Simulation) -> None:
        self._writer.write(sim)

    def write_arrays(self, step: int, time: float, positions, velocities) -> None:
        self._writer.write_arrays(step, time, positions, velocities)

    def close(self) -> None:
        self._writer.close(True)

    def __enter__(self) -> "TrajectoryWriter":
        return self

    def __exit__(self, kind, value, traceback) -> None:
        self._writer.close(kind is None)


# --- the jobs: the floc command itself -----------------------------------------------------


class JobError(RuntimeError):
    """A floc command failed: .code is its exit code (1 environment, 2 bad input, 3
    non-finite state), .message its last line on stderr."""

    def __init__(self, code: int, message: str):
        super().__init__(message)
        self.code = code
        self.message = message


def _floc_exe() -> str:
    if os.environ.get("FLOC_EXE"):
        return os.environ["FLOC_EXE"]
    prefix = _installed_prefix()  # an installed package: its prefix's bin/floc
    if prefix and os.access(prefix / "bin" / "floc", os.X_OK):
        return str(prefix / "bin" / "floc")
    built = getattr(_core, "built_exe", "")
    if built and os.path.isfile(built):
        return built
    found = shutil.which("floc")
    if found:
        return found
    raise JobError(1, "the floc command is not found (set FLOC_EXE, or install floc)")


class _SceneFile:
    """A scene as the command reads it: a Scene written to a file of its name in a
    temporary folder for the command's time (removed after), or a scene file's path."""

    def __init__(self, scene):
        self._dir = None
        if isinstance(scene, Scene):
            import tempfile
            self._dir = tempfile.mkdtemp(prefix="floc-scene-")
            self.path = os.path.join(self._dir, (scene.name or "scene") + ".toml")
            with open(self.path, "w") as f:
                f.write(scene.toml())
        else:
            self.path = os.fspath(scene)

    def __enter__(self) -> str:
        return self.path

    def __exit__(self, *exc) -> None:
        if self._dir:
            shutil.rmtree(self._dir, ignore_errors=True)


def _job(args: List[str], quiet: bool) -> List[str]:
    """Runs floc with `args`; returns the files it printed. Ctrl-C stops floc as it stops on
    a terminal (a checkpoint to resume from) and raises KeyboardInterrupt."""
    command = [_floc_exe()] + args + (["-q"] if quiet else [])
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        out, err = process.communicate()
    except KeyboardInterrupt:  # floc got the same SIGINT (one process group): let it stop
        process.send_signal(signal.SIGINT)
        process.communicate()
        raise
    if process.returncode == 130:
        raise KeyboardInterrupt
    if process.returncode != 0:
        # floc's error is its line that starts with "floc" (the help text may follow it).
        lines = [line for line in err.splitlines() if line.strip()]
        said = [line for line in lines if line.startswith("floc")]
        message = said[-1] if said else (lines[0] if lines else f"floc exited {process.returncode}")
        raise JobError(process.returncode, message)
    return [line for line in out.splitlines() if line.strip()]


def _run_result(out_dir: str, files: List[str]) -> dict:
    result = {"dir": out_dir, "files": files}
    run_json = os.path.join(out_dir, "run.json")
    if os.path.isfile(run_json):
        with open(run_json) as f:
            result["run"] = json.load(f)
    return result


def _options(set: Sequence[str], threads: Optional[int], force: bool) -> List[str]:
    args = []
    for s in set:
        args += ["--set", s]
    if threads is not None:
        args += ["--threads", str(threads)]
    if force:
        args.append("--force")
    return args


def run(scene, out: Union[str, os.PathLike], set: Sequence[str] = (), threads: Optional[int] = None,
        force: bool = False, quiet: bool = True) -> dict:
    """`floc run`: simulates the scene (a Scene, or a scene file) into `out`. Returns {"dir",
    "files", "run": run.json parsed}. A Scene is handed over as a file in a temporary folder."""
    out = os.fspath(out)
    with _SceneFile(scene) as path:
        return _run_result(out, _job(["run", path, "-o", out] + _options(set, threads, force), quiet))


def render(scene, out: Union[str, os.PathLike], set: Sequence[str] = (), threads: Optional[int] = None,
           force: bool = False, quiet: bool = True, from_trajectory: Optional[str] = None) -> dict:
    """`floc render`: simulates and records (or films `from_trajectory`) into `out`."""
    out = os.fspath(out)
    with _SceneFile(scene) as path:
        args = ["render", path, "-o", out]
        if from_trajectory:
            args += ["--from", os.fspath(from_trajectory)]
        return _run_result(out, _job(args + _options(set, threads, force), quiet))


def snapshot(scene, at: float, out: Union[str, os.PathLike] = "snapshot.png", set: Sequence[str] = (),
             size: Optional[Tuple[int, int]] = None, force: bool = False, quiet: bool = True) -> str:
    """`floc snapshot`: the PNG of the frame at time `at`; returns its path."""
    out = os.fspath(out)
    with _SceneFile(scene) as path:
        args = ["snapshot", path, "--at", repr(float(at)), "-o", out]
        if size:
            args += ["--size", f"{size[0]}x{size[1]}"]
        _job(args + _options(set, None, force), quiet)
    return out


def compare(expected: Union[str, os.PathLike], actual: Union[str, os.PathLike],
            max_diff: Optional[int] = None, rms: Optional[float] = None) -> bool:
    """`floc compare`: True when the PNGs (or folders of PNGs) agree within the tolerances;
    False when they differ (the report is written as the command writes it)."""
    args = ["compare", os.fspath(expected), os.fspath(actual)]
    if max_diff is not None:
        args += ["--max-diff", str(max_diff)]
    if rms is not None:
        args += ["--rms", repr(float(rms))]
    try:
        _job(args, False)
    except JobError as e:
        if e.code == 1:  # outside the tolerances (the report says where)
            return False
        raise
    return True


def experiment(kind: str, out: Union[str, os.PathLike], scene=None, quick: bool = False,
               set: Sequence[str] = (), args: Sequence[str] = (), quiet: bool = True) -> dict:
    """`floc experiment KIND` (encounter, ensemble, noise, delay, structure) into `out`;
    `args`: its further options (["--seeds", "8"]). Returns {"dir", "files"}."""
    out = os.fspath(out)
    with _SceneFile(scene if scene is not None else "") as path:
        command = ["experiment", kind] + ([path] if path else [])
        command += ["-o", out] + (["--quick"] if quick else []) + list(args)
        for s in set:
            command += ["--set", s]
        return {"dir": out, "files": _job(command, quiet)}
