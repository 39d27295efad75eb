"""defectmap from Python: run the pipeline, read its results as numpy arrays, call the kernels.

    import defectmap
    res = defectmap.run("site/dataset.json", "site-run", device="ref")
    for d in res.defects:
        print(d.id, d.class_name, d.measurements["length_mm"].value if "length_mm" in d.measurements else "")
    res.points, res.classes, res.instances      # (N, 3) float32 mm, (N,) int32, (N,) int32 (-1 = none)

The kernels take numpy arrays and a device ("auto", "gpu", "lavapipe", "ref" or an index; None: the
DEFECTMAP_DEVICE environment variable, else "auto") and return what their reference twins return.
"""
from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, NamedTuple

from . import _defectmap as _dm
from ._defectmap import Camera

__all__ = ["Camera", "Defect", "Measurement", "Results", "run", "load_results", "depth_warp", "scale_map",
           "project_vote", "area_integrate", "version", "__version__"]

__version__ = _dm.version().split(" ")[0]


def version() -> str:
    """The library's version, with `git describe` of the checkout it was built from."""
    return _dm.version()


class Measurement(NamedTuple):
    value: float | None
    uncertainty: float | None  # half-width of the 95 % interval, in `unit`
    unit: str


@dataclass
class Defect:
    """One defect of defects.json: `id`, `class_name`, `measurements` (name -> Measurement), and every other
    field of its record as an attribute (centroid_mm, grades, below_resolution, ...); `record` is the raw dict."""
    id: int
    class_id: int
    class_name: str
    measurements: dict[str, Measurement]
    record: dict[str, Any] = field(repr=False)

    def __getattr__(self, name: str) -> Any:
        record = self.__dict__.get("record", {})
        if name in record:
            return record[name]
        raise AttributeError(f"Defect has no field '{name}'")


@dataclass
class Results:
    """A run folder read back: the defects, the labelled point cloud as numpy arrays, and run.json."""
    out: Path
    defects: list[Defect]
    points: Any      # (N, 3) float32, mm, world frame
    colors: Any      # (N, 3) uint8
    classes: Any     # (N,) int32: class id 0..8 (README "classes"), -1 = not a defect point
    instances: Any   # (N,) int32: the defect id the point belongs to, -1 = none
    run: dict[str, Any] = field(repr=False)
    summary: dict[str, Any] = field(repr=False)


def _defect(record: dict[str, Any]) -> Defect:
    ms = {k: Measurement(v.get("value"), v.get("uncertainty"), v.get("unit", ""))
          for k, v in record.get("measurements", {}).items()}
    return Defect(record["id"], record["class"], record["class_name"], ms, record)


def load_results(out: str | os.PathLike) -> Results:
    """Reads a finished run folder (defects.json, points.ply, run.json). Raises ValueError when the folder is
    not a complete defectmap run."""
    out = Path(out)
    run_json = out / "run.json"
    if not run_json.is_file():
        raise ValueError(f"{out}: not a defectmap run folder (no run.json)")
    run_record = json.loads(run_json.read_text())
    if run_record.get("format") != "defectmap-run":
        raise ValueError(f"{run_json}: not a defectmap run.json")
    if run_record.get("status") != "complete":
        raise ValueError(f"{out}: the run is {run_record.get('status')}"
                         + (f": {run_record['error']}" if run_record.get("error") else ""))
    doc = json.loads((out / "defects.json").read_text())
    points_file = doc.get("points_file", {})
    cloud = _dm.read_points(out / (points_file.get("name", "points.ply") if isinstance(points_file, dict) else points_file))
    return Results(out, [_defect(d) for d in doc["defects"]], cloud["points"], cloud["colors"], cloud["classes"],
                   cloud["instances"], run_record, doc.get("summary", {}))


def run(dataset: str | os.PathLike, out: str | os.PathLike, config: str | os.PathLike | None = None,
        device: str | None = None) -> Results:
    """Runs the pipeline on `dataset` (dataset.json or its folder) into the run folder `out`, as
    `defectmap run DATASET --out OUT [--config CONFIG] [--device DEVICE]` does, and returns its results.
    device None: the config's, else DEFECTMAP_DEVICE, else "auto". Raises RuntimeError or ValueError with the
    message the command line would print."""
    _dm.run(Path(dataset), Path(out), None if config is None else Path(config), device or "")
    return load_results(out)


def depth_warp(depth, depth_camera: Camera, rgb_camera: Camera, depth_to_rgb, depth_scale_mm: float = 1.0,
               out_scale: float = 1.0, device: str | None = None):
    """Depth image (uint16, depth camera geometry) -> depth in the RGB camera's geometry (float32 mm, 0 = none),
    at out_scale of its resolution. depth_to_rgb: 4x4 rigid transform (mm) from the depth to the RGB camera."""
    return _dm.depth_warp(depth, depth_camera, rgb_camera, depth_to_rgb, depth_scale_mm, out_scale, device or "")


def scale_map(depth, camera: Camera, step: int = 1, edge_abs_mm: float = 10.0, edge_rel: float = 0.0,
              device: str | None = None):
    """Aligned depth (float32 mm, 0 = none) -> (sx, sy, area): mm per pixel across and down, and the tilt-aware
    footprint area of each pixel (mm^2); NaN where invalid."""
    return _dm.scale_map(depth, camera, step, edge_abs_mm, edge_rel, device or "")


def project_vote(points, views, depth_tol_abs: float = 15.0, depth_tol_rel: float = 0.02, device: str | None = None):
    """Points (N, 3) mm and views [{camera, pose (4x4 world->camera), mask (uint16 class bitmasks), depth
    (optional float32 aligned depth)}] -> {"observations", "any_defect", "per_class" (N, 9)} vote counts."""
    return _dm.project_vote(points, list(views), depth_tol_abs, depth_tol_rel, device or "")


def area_integrate(area_map, raster, class_mask: int = 0xFFFF, labels=None, label: int | None = None,
                   device: str | None = None):
    """Sum of the finite area_map values (mm^2) over the pixels whose class bitmask meets class_mask (and whose
    label equals `label`, when labels are given) -> {"sum", "count", "valid_count", "bbox"}."""
    return _dm.area_integrate(area_map, raster, class_mask, labels, label, device or "")
