"""The Python module, run by ctest (Python.Pytest) with PYTHONPATH at the build's package."""

import csv
import os
import re
import subprocess
import threading
import time

import numpy as np
import pytest

import forsense3d

SOURCE = os.environ.get("FORSENSE3D_SOURCE_DIR",
                        os.path.join(os.path.dirname(__file__), "..", ".."))
CLI = os.environ.get("FORSENSE3D_CLI", os.path.join(SOURCE, "build", "tools", "forsense3d"))
EXAMPLE = os.path.join(SOURCE, "datasets", "examples", "d455-single")


def test_a_recording_opens_with_its_frames_as_arrays():
    rec = forsense3d.open(EXAMPLE)
    assert rec.format == "capture"
    assert len(rec) == 3
    assert rec.frame_names == ["000000", "000001", "000002"]
    k = rec.depth_intrinsics
    assert (k["width_px"], k["height_px"]) == (848, 480)
    depth = rec.depth(0)
    assert depth.dtype == np.float32 and depth.shape == (480, 848)
    assert 0.5 < float(np.median(depth[depth > 0])) < 10.0
    g = rec.gravity(0)
    assert g.shape == (3,) and abs(np.linalg.norm(g) - 1.0) < 1e-9
    pose = rec.pose(0)
    assert pose.shape == (4, 4) and np.allclose(pose[3], [0, 0, 0, 1])
    with pytest.raises(IndexError):
        rec.depth(3)
    # Recording options as the command line's.
    assert len(forsense3d.open(EXAMPLE, frames="1:")) == 2
    assert forsense3d.open(EXAMPLE, intrinsics=(400, 401, 420, 240)).depth_intrinsics["fy_px"] == 401


def _cli_rows(tmp_path, *args):
    out = tmp_path / "cli"
    subprocess.run([CLI, "measure", EXAMPLE, "--quiet", "--out", str(out), *args], check=True,
                   stdout=subprocess.DEVNULL)
    with open(out / "frames.csv", newline="") as f:
        return list(csv.DictReader(f))


def test_a_numpy_frame_measures_as_the_command_line_row(tmp_path):
    rec = forsense3d.open(EXAMPLE)
    cli = _cli_rows(tmp_path)[0]
    m = forsense3d.measure_frame(rec.depth(0), rec.depth_intrinsics, gravity=rec.gravity(0))
    assert len(m.frames) == 1
    row = m.frames[0]
    assert row.status == "ok"
    for column, text in cli.items():
        if column in ("time_ms",):
            continue
        value = getattr(row, column)
        assert (value is None and text == "") or str(value) == text or \
            float(value) == pytest.approx(float(text), rel=1e-12), column
    assert row.dbh_cm == pytest.approx(float(cli["dbh_cm"]), abs=1e-9)


def test_a_whole_capture_and_its_tables(tmp_path):
    m = forsense3d.measure(EXAMPLE, method="all")
    assert {r.method for r in m.frames} == {"3d", "2d"}
    assert len(m.trees) == 2
    trees = m.dataframe("trees")
    assert list(trees["method"]) == ["3d", "2d"]
    assert 25.0 < trees.loc[0, "dbh_cm"] < 40.0
    assert len(m.dataframe("frames")) == 6


def test_the_command_lines_other_options_measure_as_it_does(tmp_path):
    cli = _cli_rows(tmp_path, "--heights", "1.0,2.0", "--volume-formula", "huber",
                    "--model", "paper")
    m = forsense3d.measure(EXAMPLE, heights=[1.0, 2.0], volume_formula="huber", model="paper")
    for row, text in zip(m.frames, cli):
        for column in ("dbh_cm", "volume_m3", "status"):
            value = getattr(row, column)
            assert str(value) == text[column] or value == pytest.approx(float(text[column]))
    # A --heights column: a field named as an identifier, the DataFrame's as in frames.csv.
    assert m.frames[0].d_1_00m_cm is not None
    assert "d_1.00m_cm" in m.dataframe("frames").columns
    with pytest.raises(ValueError, match="no measuring option \"colour\""):
        forsense3d.measure(EXAMPLE, colour=True)


def test_a_walkby_measured_to_a_dataframe(tmp_path):
    walk = tmp_path / "walk"
    forsense3d.synthesize_walkby(str(walk), rows=1, trees=4, sensor="iphone-lidar", fps=7.5,
                                 seed=11)
    m = forsense3d.measure(str(walk), all_trees=True, jobs=2)
    trees = m.dataframe("trees")
    import json
    truth = json.load(open(walk / "truth.json"))
    assert len(trees) == len(truth["trees"])
    assert trees["dbh_cm"].notna().sum() >= len(trees) - 1
    assert set(["tree_id", "dbh_cm", "x_m", "y_m", "quality"]) <= set(trees.columns)
    assert m.survey and m.survey[0].stems == len(trees)


def test_errors_are_exceptions_with_the_command_lines_messages(tmp_path):
    with pytest.raises(forsense3d.CaptureError, match="no such capture folder or recording"):
        forsense3d.open(str(tmp_path / "none"))
    with pytest.raises(ValueError, match="one of: 3d, 2d, all"):
        forsense3d.measure(EXAMPLE, method="4d")
    with pytest.raises(ValueError, match="intrinsics"):
        forsense3d.measure_frame(np.zeros((4, 4), np.float32), (1, 2, 3))
    bad = tmp_path / "bad"
    bad.mkdir()
    (bad / "capture.json").write_text("{")
    completed = subprocess.run([CLI, "info", str(bad)], capture_output=True, text=True)
    with pytest.raises(forsense3d.CaptureError) as e:
        forsense3d.open(str(bad))
    assert str(e.value) in completed.stderr


def test_measuring_releases_the_gil():
    rec = forsense3d.open(EXAMPLE)
    ticks = []
    done = threading.Event()

    def work():
        forsense3d.measure(rec)
        done.set()

    t = threading.Thread(target=work)
    t.start()
    while not done.is_set():
        ticks.append(time.monotonic())
        time.sleep(0.001)
    t.join()
    assert len(ticks) > 20  # the main thread ran while the frames were measured


def test_the_documentation_runs(tmp_path, monkeypatch):
    """Every python block of docs/python.md, in order, in one namespace, in a fresh folder."""
    text = open(os.path.join(SOURCE, "docs", "python.md")).read()
    blocks = re.findall(r"```python\n(.*?)```", text, re.S)
    assert len(blocks) >= 3
    monkeypatch.chdir(SOURCE)  # the example's paths are the repository's
    namespace = {}
    for block in blocks:
        exec(compile(block, "docs/python.md", "exec"), namespace)
