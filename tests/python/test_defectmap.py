"""The installed Python package (ctest `python_module`: PYTHONPATH is the test prefix's dist-packages).

The kernels are checked against closed forms on the reference device and, where a Vulkan device exists,
the device against the reference on seeded, awkward inputs (NaN, holes, odd sizes, image edges), with the
tolerances of the kernels' headers. DEMO_SCENE (the demo fixture's dataset) is run through defectmap.run.
"""
import json
import os
from pathlib import Path

import numpy as np
import pytest

import defectmap as dm

PREFIX = Path(os.environ["DEFECTMAP_TEST_PREFIX"])
DEMO_SCENE = Path(os.environ["DEFECTMAP_DEMO_SCENE"])
WORK = Path(os.environ["DEFECTMAP_TEST_WORK"])


def _vulkan():
    try:
        dm.area_integrate(np.ones((1, 1), np.float32), np.ones((1, 1), np.uint16), device="lavapipe")
        return True
    except RuntimeError:
        if os.environ.get("DEFECTMAP_REQUIRE_GPU") == "1":
            raise
        return False


HAVE_VULKAN = _vulkan()
gpu = pytest.mark.skipif(not HAVE_VULKAN, reason="no Vulkan device")


def test_imported_from_the_installed_prefix():
    assert Path(dm.__file__).resolve().is_relative_to(PREFIX.resolve())
    assert dm.__version__.startswith("0.")
    assert dm.version().startswith(dm.__version__)


def test_run_and_load_results(tmp_path):
    out = WORK / "python-run"
    res = dm.run(DEMO_SCENE, out, device="ref")
    assert res.run["status"] == "complete"
    assert res.run["options"]["device"] == "ref"
    assert len(res.defects) > 0
    n = res.points.shape[0]
    assert res.points.shape == (n, 3) and res.points.dtype == np.float32
    assert res.colors.shape == (n, 3) and res.colors.dtype == np.uint8
    assert res.classes.shape == (n,) and res.instances.shape == (n,)
    assert np.isfinite(res.points).all()
    assert res.classes.min() >= -1 and res.classes.max() <= 8
    ids = {d.id for d in res.defects}
    assert set(np.unique(res.instances[res.instances >= 0]).tolist()) <= ids
    doc = json.loads((out / "defects.json").read_text())
    assert [d.id for d in res.defects] == [d["id"] for d in doc["defects"]]
    for d in res.defects:
        assert d.class_name == doc["class_names"][d.class_id]
        assert len(d.centroid_mm) == 3  # a record field as an attribute
        for name, m in d.measurements.items():
            assert m.value is None or m.value >= 0, name
            assert m.uncertainty is None or m.uncertainty >= 0, name
        # each defect's points carry its class
        mine = res.instances == d.id
        if mine.any():
            assert (res.classes[mine] == d.class_id).all()
    assert (out / "run.log").stat().st_size > 0
    again = dm.load_results(out)
    assert len(again.defects) == len(res.defects)
    np.testing.assert_array_equal(again.points, res.points)


def test_errors_are_python_exceptions(tmp_path):
    with pytest.raises(ValueError, match="not a defectmap run folder"):
        dm.load_results(tmp_path)
    with pytest.raises((RuntimeError, ValueError), match="does not exist|no such|cannot"):
        dm.run(tmp_path / "nope" / "dataset.json", tmp_path / "out", device="ref")
    with pytest.raises(ValueError, match="device 'fastest'"):
        dm.area_integrate(np.ones((2, 2), np.float32), np.ones((2, 2), np.uint16), device="fastest")
    with pytest.raises(ValueError, match="raster: must have the area map's shape"):
        dm.area_integrate(np.ones((2, 3), np.float32), np.ones((3, 2), np.uint16), device="ref")
    cam = dm.Camera(8, 6, 10, 10, 3.5, 2.5)
    with pytest.raises(ValueError, match="depth: 5x6 pixels, the depth camera is 8x6"):
        dm.depth_warp(np.zeros((6, 5), np.uint16), cam, cam, np.eye(4), device="ref")
    bad = np.eye(4)
    bad[0, 0] = 2
    with pytest.raises(ValueError, match="not orthonormal"):
        dm.depth_warp(np.zeros((6, 8), np.uint16), cam, cam, bad, device="ref")


# ---- kernels: closed forms on the reference ----

def _area_inputs(seed, h=37, w=53):
    rng = np.random.default_rng(seed)
    area = rng.uniform(0.01, 0.5, (h, w)).astype(np.float32)
    area[rng.random((h, w)) < 0.05] = np.nan
    raster = np.where(rng.random((h, w)) < 0.3, 1 << rng.integers(0, 9, (h, w)), 0).astype(np.uint16)
    labels = rng.integers(0, 4, (h, w)).astype(np.int32)
    return area, raster, labels


def test_area_integrate_reference_is_the_masked_sum():
    area, raster, labels = _area_inputs(11)
    for mask, label in [(0x1FF, None), (0x001, None), (0x104, 2)]:
        r = dm.area_integrate(area, raster, mask, labels if label is not None else None, label, device="ref")
        sel = (raster & mask) != 0
        if label is not None:
            sel &= labels == label
        assert r["count"] == int(sel.sum())
        assert r["valid_count"] == int((sel & np.isfinite(area)).sum())
        assert r["sum"] == pytest.approx(float(np.nansum(area[sel].astype(np.float64))), rel=1e-12)
        ys, xs = np.nonzero(sel)
        assert r["bbox"] == (xs.min(), ys.min(), xs.max(), ys.max())
    empty = dm.area_integrate(area, np.zeros_like(raster), 1, device="ref")
    assert empty["count"] == 0 and empty["bbox"] is None


def test_scale_map_reference_closed_form():
    cam = dm.Camera(41, 29, 35.0, 37.0, 20.0, 14.0)
    depth = np.full((29, 41), 700.0, np.float32)
    depth[5, 7] = 0  # a hole
    sx, sy, area = dm.scale_map(depth, cam, device="ref")
    valid = depth > 0
    np.testing.assert_array_equal(sx[valid], (depth / np.float32(35.0))[valid])
    np.testing.assert_array_equal(sy[valid], (depth / np.float32(37.0))[valid])
    assert np.isnan(sx[5, 7]) and np.isnan(area[5, 7])
    # a fronto-parallel plane: each pixel's footprint is (d/fx)(d/fy) (away from the hole and the border)
    inner = area[10:20, 15:35]
    np.testing.assert_allclose(inner, 700.0 ** 2 / (35.0 * 37.0), rtol=1e-4)


def test_depth_warp_reference_identity_rig_keeps_the_depth():
    cam = dm.Camera(48, 36, 40.0, 40.0, 23.5, 17.5)
    depth = np.full((36, 48), 800, np.uint16)
    out = dm.depth_warp(depth, cam, cam, np.eye(4), device="ref")
    assert out.shape == (36, 48) and out.dtype == np.float32
    np.testing.assert_allclose(out[2:-2, 2:-2], 800.0, rtol=1e-6)
    half = dm.depth_warp(depth, cam, cam, np.eye(4), out_scale=0.5, device="ref")
    assert half.shape == (18, 24)


def test_project_vote_reference_counts_the_mask_class():
    cam = dm.Camera(64, 48, 50.0, 50.0, 31.5, 23.5)
    mask = np.zeros((48, 64), np.uint16)
    mask[:, 32:] = 1 << 2  # spalling on the right half
    # points on a plane 600 mm in front: x < 0 projects left of the centre, x > 0 right
    pts = np.array([[-100, 0, 600], [100, 0, 600], [100, 0, -600]], np.float32)
    views = [dict(camera=cam, pose=np.eye(4), mask=mask)] * 3
    r = dm.project_vote(pts, views, device="ref")
    np.testing.assert_array_equal(r["observations"], [3, 3, 0])
    np.testing.assert_array_equal(r["any_defect"], [0, 3, 0])
    assert r["per_class"].shape == (3, 9)
    np.testing.assert_array_equal(r["per_class"][1], [0, 0, 3, 0, 0, 0, 0, 0, 0])


# ---- kernels: the device against the reference ----

def _rig():
    depth_cam = dm.Camera(61, 47, 45.0, 45.5, 30.2, 23.1, [0.02, -0.01])
    rgb_cam = dm.Camera(97, 63, 80.0, 80.0, 48.3, 31.4, [-0.04, 0.01, 0.001, -0.0005])
    t = np.eye(4)
    t[:3, 3] = [32.0, 1.0, -2.0]
    a = np.deg2rad(6.0)
    t[:3, :3] = [[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]]
    return depth_cam, rgb_cam, t


@gpu
@pytest.mark.parametrize("seed", [3, 17])
def test_area_integrate_device_matches_reference(seed):
    area, raster, labels = _area_inputs(seed, 129, 257)
    for mask, label in [(0x1FF, None), (0x010, None), (0x104, 1)]:
        args = (area, raster, mask, labels if label is not None else None, label)
        r, g = dm.area_integrate(*args, device="ref"), dm.area_integrate(*args, device="lavapipe")
        assert (g["count"], g["valid_count"], g["bbox"]) == (r["count"], r["valid_count"], r["bbox"])
        assert g["sum"] == pytest.approx(r["sum"], rel=1e-5)


@gpu
def test_depth_warp_and_scale_map_device_match_reference():
    depth_cam, rgb_cam, t = _rig()
    rng = np.random.default_rng(5)
    v, u = np.mgrid[0:47, 0:61]
    depth = (650 + 3 * u + rng.normal(0, 1.0, u.shape)).astype(np.uint16)
    depth[rng.random(depth.shape) < 0.03] = 0  # dropouts
    depth[:, 40:] += 200                        # a depth edge
    r = dm.depth_warp(depth, depth_cam, rgb_cam, t, device="ref")
    g = dm.depth_warp(depth, depth_cam, rgb_cam, t, device="lavapipe")
    assert (r > 0).mean() > 0.3
    differ = np.abs(g - r) > 1e-3 * np.maximum(1.0, r)
    assert differ.mean() <= 0.001  # winners differ only within rounding of a pixel boundary
    rs, gs = dm.scale_map(r, rgb_cam, step=2, device="ref"), dm.scale_map(r, rgb_cam, step=2, device="lavapipe")
    for a, b in zip(rs, gs):
        np.testing.assert_array_equal(np.isnan(a), np.isnan(b))
    ok = ~np.isnan(rs[0])
    np.testing.assert_array_max_ulp(gs[0][ok], rs[0][ok], maxulp=1)
    np.testing.assert_array_max_ulp(gs[1][ok], rs[1][ok], maxulp=1)
    ok = ~np.isnan(rs[2])
    np.testing.assert_allclose(gs[2][ok], rs[2][ok], rtol=1e-5)


@gpu
def test_project_vote_device_matches_reference():
    rng = np.random.default_rng(9)
    cam = dm.Camera(80, 45, 60.0, 60.0, 39.5, 22.5, [-0.03])
    pts = np.column_stack([rng.uniform(-400, 1400, 5001), rng.uniform(-300, 900, 5001), rng.uniform(-50, 50, 5001)]).astype(np.float32)
    views = []
    for k in range(5):
        mask = np.where(rng.random((45, 80)) < 0.15, 1 << rng.integers(0, 9, (45, 80)), 0).astype(np.uint16)
        pose = np.eye(4)
        pose[:3, 3] = [-150.0 * k, -300.0, 700.0]  # cameras looking down +z from z = -700
        depth = np.full((45, 80), 700.0, np.float32) if k % 2 else None
        views.append(dict(camera=cam, pose=pose, mask=mask, depth=depth))
    r = dm.project_vote(pts, views, device="ref")
    g = dm.project_vote(pts, views, device="lavapipe")
    assert (r["observations"] > 0).mean() > 0.3
    differ = (r["observations"] != g["observations"]) | (r["per_class"] != g["per_class"]).any(axis=1)
    assert differ.mean() <= 0.002  # projections within rounding of a pixel boundary only
