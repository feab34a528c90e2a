"""forsense3d: standing-tree stem diameters, straightness and volume from depth cameras.

Open any capture or recording the command line reads, get its frames as numpy arrays, measure
a numpy depth frame or a whole recording (one tree, or every tree of a walk-by), and get the
rows as dataclasses or, where pandas is installed, DataFrames. The columns are those of the
command line's frames.csv, trees.csv, profiles.csv and logs.csv (docs/outputs.md).
"""

from __future__ import annotations

import csv
import dataclasses
import io
import os
import re
from typing import Any, Dict, List, Optional, Sequence

from . import _core
from ._core import CaptureError, Recording  # noqa: F401  (re-exported)

__all__ = [
    "CaptureError",
    "Measurement",
    "Recording",
    "measure",
    "measure_frame",
    "open",
    "presets",
    "synthesize",
    "synthesize_walkby",
    "version",
]

version: str = _core.version


def _lut_cache_dir() -> str:
    """Where the chord LUTs are kept, as the command line keeps them."""
    if os.environ.get("FORSENSE3D_CACHE_DIR"):
        return os.environ["FORSENSE3D_CACHE_DIR"]
    if os.environ.get("XDG_CACHE_HOME"):
        return os.path.join(os.environ["XDG_CACHE_HOME"], "forsense3d")
    if os.environ.get("HOME"):
        return os.path.join(os.environ["HOME"], ".cache", "forsense3d")
    return ""


def _value(text: str) -> Any:
    """A CSV cell: None when empty, else an int, a float or the text."""
    if text == "":
        return None
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


_ROW_TYPES: Dict[str, type] = {}


def _field(column: str) -> str:
    """A column's name as a Python identifier: `d_1.30m_cm` (a --heights column) as
    `d_1_30m_cm`."""
    name = re.sub(r"\W", "_", column)
    return "_" + name if name[:1].isdigit() else name


def _row_type(table: str, columns: Sequence[str]) -> type:
    """A frozen dataclass per table, its fields the table's columns (as identifiers; the
    columns' own names in its `columns` attribute)."""
    key = table + ":" + ",".join(columns)
    if key not in _ROW_TYPES:
        name = {"frames": "FrameRow", "trees": "TreeRow", "profiles": "ProfileRow",
                "logs": "LogRow", "survey": "SurveyRow"}[table]
        kind = dataclasses.make_dataclass(
            name, [(_field(c), Any) for c in columns], frozen=True)
        kind.columns = tuple(columns)
        _ROW_TYPES[key] = kind
    return _ROW_TYPES[key]


def _rows(table: str, text: Optional[str]) -> List[Any]:
    if not text:
        return []
    reader = csv.reader(io.StringIO(text))
    columns = next(reader)
    kind = _row_type(table, columns)
    return [kind(*[_value(c) for c in record]) for record in reader if record]


@dataclasses.dataclass
class Measurement:
    """What measuring gave: rows per table, as the command line's CSV files hold them."""

    frames: List[Any]
    trees: List[Any]
    profiles: List[Any]
    logs: List[Any]
    survey: List[Any]
    warnings: List[str]

    def dataframe(self, table: str = "trees"):
        """The table ("frames", "trees", "profiles", "logs" or "survey") as a pandas
        DataFrame; needs pandas."""
        import pandas as pd  # only where asked for

        rows = getattr(self, table)
        if rows:
            return pd.DataFrame([dataclasses.astuple(r) for r in rows],
                                columns=list(type(rows[0]).columns))
        return pd.DataFrame()


def _measurement(tables: Dict[str, Any]) -> Measurement:
    return Measurement(
        frames=_rows("frames", tables["frames"]),
        trees=_rows("trees", tables["trees"]),
        profiles=_rows("profiles", tables["profiles"]),
        logs=_rows("logs", tables["logs"]),
        survey=_rows("survey", tables["survey"]),
        warnings=list(tables["warnings"]),
    )


def open(path: str, format: Optional[str] = None, frames: Optional[str] = None, every: int = 1,
         intrinsics: Optional[Sequence[float]] = None, keep_low_confidence: bool = False,
         colour_within_ms: float = 20.0) -> Recording:
    """Opens a capture folder or recording (its format detected, or `format`: capture, bag,
    rosbag2, mcap, stray, tum, scanner3d), as `forsense3d info` does. `frames` is "A:B",
    `intrinsics` (fx, fy, cx, cy) replaces the recording's. Raises CaptureError naming the
    file and what is wrong, ValueError for a bad option."""
    return _core.open_recording(path, format, frames, every,
                                list(intrinsics) if intrinsics is not None else None,
                                keep_low_confidence, colour_within_ms)


_OPEN_OPTIONS = ("format", "frames", "every", "intrinsics", "keep_low_confidence",
                 "colour_within_ms")


def _extra(options: Dict[str, Any]) -> Dict[str, Any]:
    """The command line's other measuring options, as the native part takes them."""
    out = dict(options)
    for key in ("products", "tags", "gps"):
        if key in out:
            out[key] = os.fspath(out[key])
    if "heights" in out:
        out["heights"] = [float(h) for h in out["heights"]]
    return out


def measure(path_or_recording, method: str = "3d", all_trees: bool = False, jobs: int = 1,
            dbh_height_m: float = 1.4, min_tree_frames: int = 3, estimate_poses: bool = True,
            origin: Optional[Sequence[float]] = None, **options) -> Measurement:
    """Measures a capture or recording as `forsense3d measure` does: `method` (--method 3d,
    2d or all), `all_trees` (--all-trees: a walk-by), `jobs` (--jobs), `dbh_height_m`
    (--dbh-height), `min_tree_frames` (the frames a stem needs to be a tree), `estimate_poses`
    (False: --no-odometry), `origin` (latitude, longitude, heading: --origin LAT,LON --heading
    DEG). The command line's other options by their long names with "_" for "-": `model`,
    `heights` (a list), `volume_formula`, `products`, `fixed_log_length`, `no_align`,
    `upsample`, `grabcut`, `tags`, `area`, `gps`, `max_gap_2d_px` (--2d-max-gap-px),
    `reject_cut_2d` (--2d-reject-cut); and for a path, the options that open it (see `open`).
    Releases the GIL while measuring."""
    open_options = {k: v for k, v in options.items() if k in _OPEN_OPTIONS}
    extra = {k: v for k, v in options.items() if k not in _OPEN_OPTIONS}
    recording = path_or_recording
    if not isinstance(recording, Recording):
        recording = open(os.fspath(path_or_recording), **open_options)
    elif open_options:
        raise ValueError("open options are for a path, not an opened recording")
    return _measurement(_core.measure_recording(
        recording, method, all_trees, jobs, dbh_height_m, min_tree_frames, estimate_poses,
        list(origin) if origin is not None else None, _lut_cache_dir(), _extra(extra)))


def measure_frame(depth, intrinsics, gravity=None, method: str = "3d",
                  dbh_height_m: float = 1.4, **options) -> Measurement:
    """Measures one depth frame given as a 2-D array of metres (0: no depth) with the camera's
    `intrinsics`, (fx, fy, cx, cy) or a dict with fx_px, fy_px, cx_px, cy_px, and its `gravity`
    (a vector pointing down in the camera frame; None: estimated from the scene), as `measure`
    measures a one-frame capture, with its measuring options. Releases the GIL while
    measuring."""
    if isinstance(intrinsics, dict):
        intrinsics = [intrinsics["fx_px"], intrinsics["fy_px"], intrinsics["cx_px"],
                      intrinsics["cy_px"]]
    return _measurement(_core.measure_array(
        depth, [float(v) for v in intrinsics],
        [float(v) for v in gravity] if gravity is not None else None, method, dbh_height_m,
        _lut_cache_dir(), _extra(options)))


def presets() -> Dict[str, str]:
    """The synthetic scene presets by name, with their descriptions."""
    return dict(_core.presets())


def synthesize(out: str, preset: Optional[str] = None, scene_json: Optional[str] = None,
               overwrite: bool = False) -> None:
    """Renders a synthetic capture (a preset, or a scene's JSON: docs/synthetic-scenes.md) into
    the capture folder `out`, with its truth.json, as `forsense3d synth` does."""
    _core.synthesize(os.fspath(out), preset, scene_json, overwrite)


def synthesize_walkby(out: str, rows: int = 1, trees: int = 10, sensor: str = "d455-848x480",
                      fps: float = 30.0, seed: int = 2027, forks: float = 0.0,
                      overwrite: bool = False) -> None:
    """Renders a synthetic walk-by past `rows` planted rows of `trees` planting positions, as
    `forsense3d synth --walkby` does, into the capture folder `out`."""
    _core.synthesize_walkby(os.fspath(out), rows, trees, sensor, fps, seed, forks, overwrite)
