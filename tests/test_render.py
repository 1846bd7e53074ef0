"""Pictures from saved states: snapshots not blank and showing the quilt, exact replay, video."""

import numpy as np
import pytest

from quiltroll import engine, render, scenario_io


@pytest.fixture(scope="module")
def tiny():
    sc = scenario_io.default().replace(quilt={"columns": 2, "grid": "full", "rows": 35, "row_grading": "uniform", "length_m": 2.0},
                                   greenhouse={"apron_m": 0.0})
    res = engine.simulate(sc, duration_s=3.0, keep_states=0.5)
    return sc, res, render.Replay.from_result(sc, res)


def _quilt_pixels(img):
    """Fraction of pixels of the quilt's orange-brown hue (red > green > blue, clearly warm)."""
    r, g, b = (img[..., k].astype(int) for k in range(3))
    return np.mean((r > g) & (g > b) & (r - b > 40))


def test_snapshots_have_size_content_and_quilt(tiny, tmp_path):
    sc, res, rep = tiny
    files = render.snapshots(rep, [0.0, 3.0], tmp_path, width=320, height=240)
    assert len(files) == 4  # 2 times x (3d, side)
    import imageio.v3 as iio

    for f in files:
        img = iio.imread(f)
        assert img.shape == (240, 320, 3)
        assert img.std() > 10  # not blank
        # the quilt lies across the roof in the 3D view and wraps the shaft in the side view (its
        # rods, seen end-on in the side view, cover at least pi/4 of what box fragments did:
        # measured 0.73 % of the pixels at t = 0)
        assert _quilt_pixels(img) > 0.005, f.name


def test_replay_reproduces_the_run_exactly(tiny, tmp_path):
    sc, res, rep = tiny
    for i, row in enumerate(rep.record):
        c = rep.shaft_center(i)
        assert c[0] == res.channels["shaft_y_m"][row] and c[1] == res.channels["shaft_z_m"][row]
    # the saved file holds the same states bit for bit
    res.save(tmp_path)
    again = render.Replay.from_dir(tmp_path)
    np.testing.assert_array_equal(again.qpos, rep.qpos)
    np.testing.assert_array_equal(again.record, rep.record)


def test_video_has_one_frame_per_saved_state(tiny, tmp_path):
    sc, res, rep = tiny
    p = render.video(rep, tmp_path / "v.mp4", fps=5, width=320, height=240)
    import imageio_ffmpeg

    frames, _ = imageio_ffmpeg.count_frames_and_secs(str(p))
    assert frames == len(rep.t_s) == 7  # 0.01 s, every 0.5 s to 2.51 s, and the final 3.0 s


def test_side_view_figure(tiny):
    sc, res, rep = tiny
    fig = render.side_view_figure(rep, [0.0, 3.0])
    lines = fig.axes[0].get_lines()
    assert len(lines) == 3  # roof + two times
    import matplotlib.pyplot as plt

    plt.close(fig)


def test_glfw_without_display_is_a_clear_error_not_an_abort():
    # mujoco imported before quiltroll with MUJOCO_GL unset picks GLFW; without a display GLFW
    # fails once and aborts the process on the next try (seen in a Table 2 study): the renderer
    # refuses it up front with an error naming MUJOCO_GL
    import os
    import subprocess
    import sys

    code = ("import mujoco\n"
            "from quiltroll import render\n"
            "m = mujoco.MjModel.from_xml_string('<mujoco/>')\n"
            "for _ in range(2):\n"
            "    try:\n"
            "        render._renderer(m, 8, 8)\n"
            "    except RuntimeError as exc:\n"
            "        print('refused:', exc)\n")
    env = {k: v for k, v in os.environ.items() if k not in ("MUJOCO_GL", "DISPLAY", "PYOPENGL_PLATFORM")}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert out.stdout.count("refused:") == 2 and "MUJOCO_GL" in out.stdout
