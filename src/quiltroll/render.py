"""Pictures of a roll-up from saved states (never simulate here): MuJoCo offscreen snapshots from a
3D view and a side view along the shaft axis, an MP4/GIF animation with time, torque and slope
overlaid, and a matplotlib side view of the fragments that needs no OpenGL.

Headless rendering uses EGL (Mesa's software renderer on a machine without a GPU) unless
``MUJOCO_GL`` is set, e.g. to ``osmesa``. MuJoCo reads ``MUJOCO_GL`` when it is first imported:
the ``quiltroll`` command sets the EGL default before it imports anything (``cli.entry``); a
program of its own sets it before ``import mujoco``. Importing ``quiltroll`` changes nothing.
"""

from __future__ import annotations

import os
import platform
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np
import pandas as pd

from quiltroll import atomic
from quiltroll.errors import ScenarioError
from quiltroll.model import Built, build
from quiltroll.scenario import Scenario
from quiltroll.scenario_io import load

@dataclass
class Replay:
    """A finished run: its scenario, model, saved states and channels."""

    scenario: Scenario
    built: Built
    t_s: np.ndarray
    qpos: np.ndarray
    record: np.ndarray
    channels: pd.DataFrame

    @classmethod
    def from_dir(cls, run_dir: str | Path) -> "Replay":
        d = Path(run_dir)
        for f in ("scenario.toml", "states.npz", "timeseries.csv"):
            if not (d / f).exists():
                raise ScenarioError(str(d), f"has no {f}: give the --out directory of 'quiltroll run'")
        sc = load(d / "scenario.toml")
        st = np.load(d / "states.npz")
        return cls(sc, build(sc), st["t_s"], st["qpos"], st["record"], pd.read_csv(d / "timeseries.csv"))

    @classmethod
    def from_result(cls, sc: Scenario, res, built: Built | None = None) -> "Replay":
        return cls(sc, built or build(sc), res.states["t_s"], res.states["qpos"], res.states["record"],
                   res.to_pandas())

    def index(self, t_s: float) -> int:
        """Saved state nearest to time ``t_s``."""
        return int(np.argmin(np.abs(self.t_s - t_s)))

    def data_at(self, i: int) -> mujoco.MjData:
        """MjData with the saved state ``i`` and its kinematics."""
        d = mujoco.MjData(self.built.model)
        d.qpos[:] = self.qpos[i]
        d.time = float(self.t_s[i])
        mujoco.mj_kinematics(self.built.model, d)
        return d

    def shaft_center(self, i: int) -> np.ndarray:
        """Shaft centre (y, z) [m] of saved state ``i`` (as the engine computes it)."""
        return self.built.center_yz(self.data_at(i))


def _cameras(rep: Replay, d: mujoco.MjData) -> dict[str, mujoco.MjvCamera]:
    gh = rep.scenario.greenhouse
    c = rep.shaft_center(rep.index(d.time))
    iso = mujoco.MjvCamera()
    iso.lookat[:] = [0.0, 0.45 * gh.span_m, 0.35 * gh.ridge_height_m]
    iso.distance = 1.6 * max(gh.length_m, gh.span_m)
    iso.azimuth, iso.elevation = 60.0, -25.0  # from the front (foot) side and one end
    side = mujoco.MjvCamera()
    side.lookat[:] = [0.5 * gh.length_m, c[0], c[1]]
    side.distance = 0.9
    side.azimuth, side.elevation = 180.0, 0.0  # along the shaft axis, at the right end of the roll
    return {"3d": iso, "side": side}


def _renderer(model: mujoco.MjModel, height: int, width: int) -> mujoco.Renderer:
    """An offscreen renderer, or RuntimeError where GLFW would need a display it has not got.

    MuJoCo picks its OpenGL backend when it is first imported: a program that imports ``mujoco``
    before setting ``MUJOCO_GL`` gets GLFW, and on a headless
    machine GLFW fails once and then aborts the process on the next try.
    """
    backend = getattr(getattr(mujoco, "GLContext", None), "__module__", "")
    if backend.endswith("glfw") and platform.system() == "Linux" and not os.environ.get("DISPLAY"):
        raise RuntimeError("MuJoCo's GLFW backend needs a display: set MUJOCO_GL=egl (or osmesa) "
                           "before mujoco is imported")
    return mujoco.Renderer(model, height, width)


def snapshots(rep: Replay, times_s, out_dir: str | Path, width: int = 640, height: int = 480) -> list[Path]:
    """PNG snapshots ``snap_{view}_t{time}.png`` of the 3D and side views at the saved states
    nearest to ``times_s``."""
    import imageio.v3 as iio

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    files = []
    with _renderer(rep.built.model, height, width) as r:
        for t in times_s:
            i = rep.index(t)
            d = rep.data_at(i)
            for view, cam in _cameras(rep, d).items():
                r.update_scene(d, camera=cam)
                f = out / f"snap_{view}_t{rep.t_s[i]:06.1f}.png"
                with atomic.replacing(f) as tmp:
                    iio.imwrite(tmp, r.render())
                files.append(f)
    return files


def _overlay(img: np.ndarray, text: str) -> np.ndarray:
    from PIL import Image, ImageDraw

    im = Image.fromarray(img)
    draw = ImageDraw.Draw(im)
    draw.rectangle([0, 0, im.width, 22], fill=(0, 0, 0))
    draw.text((6, 5), text, fill=(255, 255, 255))
    return np.asarray(im)


def video(rep: Replay, path: str | Path, fps: float = 10.0, width: int = 640, height: int = 480,
          view: str = "3d") -> Path:
    """Animation of the whole run from its saved states, one frame per saved state, with time,
    torque and slope overlaid. MP4 (H.264) through imageio-ffmpeg; a ``.gif`` path writes a GIF,
    and so does an MP4 request where no ffmpeg encoder can be found. Returns the path written."""
    import imageio.v2 as iio2

    p = Path(path)
    if p.suffix != ".gif":
        try:
            import imageio_ffmpeg

            imageio_ffmpeg.get_ffmpeg_exe()
        except (ImportError, RuntimeError):
            p = p.with_suffix(".gif")
    ch = rep.channels
    kw = {"fps": fps} if p.suffix != ".gif" else {"duration": 1.0 / fps}
    if p.suffix != ".gif":
        kw.update(codec="libx264", macro_block_size=8)
    with atomic.replacing(p) as tmp, _renderer(rep.built.model, height, width) as r, iio2.get_writer(tmp, **kw) as w:
        for i in range(len(rep.t_s)):
            d = rep.data_at(i)
            r.update_scene(d, camera=_cameras(rep, d)[view])
            row = ch.iloc[int(rep.record[i])]
            w.append_data(_overlay(r.render(), f"t = {row['t_s']:6.1f} s   torque = {row['torque_Nm']:6.2f} N m"
                                               f"   slope = {row['slope_deg']:5.1f} deg"))
    return p


def side_view_figure(rep: Replay, times_s):
    """Matplotlib side view (y-z) of the fragments of the middle column and the shaft at chosen
    times, over the roof profile: usable where OpenGL rendering is not."""
    from matplotlib.figure import Figure
    from matplotlib.patches import Circle

    b = rep.built
    prof = b.profile
    u = np.linspace(0, prof.total_length_m, 400)
    roof = prof.point(u)
    fig = Figure(figsize=(9, 6))
    ax = fig.subplots()
    ax.plot(roof[:, 0], roof[:, 1], color="0.4", lw=2, label="roof")
    col = b.frag_body[:, b.frag_body.shape[1] // 2]
    r0 = rep.scenario.shaft.radius_m
    for k, t in enumerate(times_s):
        i = rep.index(t)
        d = rep.data_at(i)
        xy = d.xipos[col][:, 1:]
        ax.plot(xy[:, 0], xy[:, 1], ".-", ms=3, lw=0.8, color=f"C{k}", label=f"t = {rep.t_s[i]:.1f} s")
        c = rep.shaft_center(i)
        ax.add_patch(Circle(c, r0, color=f"C{k}", fill=False))
    ax.set_aspect("equal")
    ax.set_xlabel("y [m] (across the span)")
    ax.set_ylabel("z [m]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig
