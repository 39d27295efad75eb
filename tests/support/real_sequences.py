"""Runs defectmap with the built-in classical detector on every real RGB-D sequence in shared/data (7-Scenes
kitchen, slambook2 house, Open3D's Redwood living room) and checks that whatever it finds is physically possible:
every measurement finite and >= 0, every interval >= 0, no graded crack of zero length, a crack whose width is
below its resolution said to be so, and defects.json valid against the schema. The sequences are read where they
lie; each run goes to a temporary folder. These are kitchens and living rooms, not concrete: the point is what
the numbers may be, not what they are.
Usage: /usr/bin/python3 real_sequences.py DEFECTMAP_BIN SCHEMA SHARED_DATA
Exits 77 (skipped) when SHARED_DATA is missing."""
import json
import math
import os
import subprocess
import sys
import tempfile

import jsonschema

BIN, SCHEMA, DATA = (os.path.abspath(a) for a in sys.argv[1:4])
if not os.path.isdir(DATA):
    print(f"shared data not found at {DATA}")
    sys.exit(77)


def kitchen(d):
    d = os.path.join(d, "rgbd-7scenes-kitchen")
    frames = []
    for i in range(0, 300, 10):
        n = os.path.join(d, "frame-%06d" % i)
        frames.append({"rgb": n + ".color.jpg", "depth": n + ".depth.png", "pose": n + ".pose.txt"})
    return {"rgb_camera": {"k_file": os.path.join(d, "camera-intrinsics.txt"), "width": 640, "height": 480},
            "depth_camera": "registered", "frames": frames}


def house(d):
    d = os.path.join(d, "rgbd-slambook2-house")
    return {"rgb_camera": {"fx": 518.0, "fy": 519.0, "cx": 325.5, "cy": 253.5, "width": 640, "height": 480},
            "depth_camera": "registered",
            "frames": [{"rgb": os.path.join(d, "color/%d.png" % i), "depth": os.path.join(d, "depth/%d.pgm" % i)}
                       for i in range(1, 6)],
            "poses": {"format": "txyz_qxyzw", "path": os.path.join(d, "pose.txt")}}


def redwood(d):
    d = os.path.join(d, "rgbd-open3d-testdata", "RGBD")
    return {"rgb_camera": {"fx": 525.0, "fy": 525.0, "cx": 319.5, "cy": 239.5, "width": 640, "height": 480},
            "depth_camera": "registered",
            "frames": [{"rgb": os.path.join(d, "color/%05d.jpg" % i), "depth": os.path.join(d, "depth/%05d.png" % i)}
                       for i in range(5)],
            "poses": {"format": "redwood_log", "path": os.path.join(d, "trajectory.log")}}


def impossible(defect):
    """What in one defect could not be so: a list of reasons."""
    out = []
    for key, m in defect["measurements"].items():
        for part in ("value", "uncertainty"):
            v = m.get(part)
            if v is None:
                continue
            if not (isinstance(v, (int, float)) and math.isfinite(v)):
                out.append(f"{key}.{part} = {v!r} is not a finite number")
            elif v < 0 and key != "orientation_deg":
                out.append(f"{key}.{part} = {v} < 0")
    m = defect["measurements"]
    if defect["class_name"] == "crack":
        length = m.get("length_mm", {}).get("value")
        if defect["grades"] and not (length and length > 0):
            out.append(f"graded with length {length}")
        w = m.get("mean_width_mm")
        if w and w["value"] == 0 and not defect.get("below_resolution"):
            out.append("zero width not marked below_resolution")
        mx = m.get("max_width_mm")
        if w and mx and mx["value"] < w["value"]:
            out.append(f"max width {mx['value']} < mean width {w['value']}")
    return out


schema = json.load(open(SCHEMA))
failed = False
for name, make in (("7scenes-kitchen", kitchen), ("slambook2-house", house), ("redwood-livingroom", redwood)):
    with tempfile.TemporaryDirectory(prefix="dm_real_") as tmp:
        ds = os.path.join(tmp, "dataset.json")
        json.dump(make(DATA), open(ds, "w"), indent=1)
        out = os.path.join(tmp, "run")
        r = subprocess.run([BIN, "-q", "run", ds, "--out", out, "--detector", "classical", "--device", "ref"],
                           capture_output=True, text=True)
        if r.returncode != 0:
            print(f"{name}: defectmap run failed ({r.returncode}): {r.stderr.strip()[-400:]}")
            failed = True
            continue
        doc = json.load(open(os.path.join(out, "defects.json")))
        try:
            jsonschema.validate(doc, schema)
        except jsonschema.ValidationError as e:
            print(f"{name}: defects.json does not match the schema: {e.message}")
            failed = True
        bad = [(d["id"], why) for d in doc["defects"] for why in impossible(d)]
        widths = [d["measurements"]["mean_width_mm"]["value"] for d in doc["defects"] if "mean_width_mm" in d["measurements"]]
        print(f"{name}: {len(doc['defects'])} defects, {len(widths)} crack widths "
              f"(max {max(widths) if widths else 0:.2f} mm), {len(bad)} impossible values")
        for id_, why in bad[:10]:
            print(f"  defect {id_}: {why}")
        failed |= bool(bad)
sys.exit(1 if failed else 0)
