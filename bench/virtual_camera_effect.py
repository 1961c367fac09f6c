#!/usr/bin/env python3
"""What leaving the virtual camera off costs, for an ideal KITTI-trained detector.

MonoLSS's depth is exp(-raw) * scale_depth: scale_depth undoes the resize to the network input,
nothing undoes the focal length, so a network trained at KITTI's f_K = 721.5377 px predicts, on an
image of focal f, depths scaled by f_K / f (an object's apparent size is all it sees). This
script renders synthetic scenes with a camera of one's own (`monolss synth scenes --camera`),
takes the ground truth as an ideal detector's output with that scaling applied along each
object's ray (off) or not (on: what the virtual camera gives), and evaluates both with the
devkit-exact evaluator. Usage: PYTHONPATH=build/release/python bench/virtual_camera_effect.py
"""
import os
import subprocess
import sys
import tempfile

import numpy as np

import monolss

F_KITTI = 721.5377
CAMERAS = [  # (name, fx,fy,cx,cy, WxH)
    ("1080p dashcam, f 1000", "1000,1000,960,540", "1920x1080"),
    ("720p wide, f 650", "650,650,640,360", "1280x720"),
    ("VGA webcam, f 500", "500,500,320,240", "640x480"),
    ("1080p narrow, f 1400", "1400,1400,960,540", "1920x1080"),
    ("3 % off KITTI's, f 700", "700,700,609.5593,172.854", "1242x375"),
]
BINARY = os.environ.get("MONOLSS_BINARY", "build/release/monolss")


def read_labels(root, ids, score):
    annos = []
    for i in ids:
        rows = [l.split() for l in open(f"{root}/training/label_2/{i}.txt") if l.strip()]
        a = {"name": np.array([r[0] for r in rows]),
             "truncated": np.array([float(r[1]) for r in rows]),
             "occluded": np.array([int(float(r[2])) for r in rows]),
             "alpha": np.array([float(r[3]) for r in rows]),
             "bbox": np.array([[float(v) for v in r[4:8]] for r in rows]).reshape(-1, 4),
             "dimensions": np.array([[float(v) for v in r[8:11]] for r in rows]).reshape(-1, 3),
             "location": np.array([[float(v) for v in r[11:14]] for r in rows]).reshape(-1, 3),
             "rotation_y": np.array([float(r[14]) for r in rows])}
        if score:
            a["score"] = np.ones(len(rows))
        annos.append(a)
    return annos


def main():
    frames = int(sys.argv[1]) if len(sys.argv) > 1 else 60
    print(f"| camera | f_K / f | Car AP3D mod. @0.7 off / on | @0.5 off / on | BEV @0.5 off / on |")
    print(f"|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for name, camera, size in CAMERAS:
            root = f"{tmp}/{size}_{camera.split(',')[0]}"
            subprocess.run([BINARY, "synth", "scenes", "--out", root, "--frames", str(frames), "--camera", camera,
                            "--size", size, "--classes", "Car", "--seed", "7"], check=True, capture_output=True)
            ids = [f"{i:06d}" for i in range(frames)]
            gt = read_labels(root, ids, False)
            k = F_KITTI / float(camera.split(",")[0])
            row = [name, f"{k:.3f}"]
            cells = {}
            for mode, scale in (("off", k), ("on", 1.0)):
                dt = read_labels(root, ids, True)
                for a in dt:
                    keep = a["name"] != "DontCare"
                    for key in a:
                        a[key] = a[key][keep]
                    a["location"] = a["location"] * scale  # depth along each object's ray
                strict = monolss.evaluate_frames(gt, dt, dimensions="hwl", classes=["Car"])
                loose = monolss.evaluate_frames(gt, dt, dimensions="hwl", classes=["Car"], overlaps="loose")
                cells[mode] = (strict.ap("Car", "3d"), loose.ap("Car", "3d"), loose.ap("Car", "bev"))
            for i in range(3):
                row.append(f"{cells['off'][i]:.1f} / {cells['on'][i]:.1f}")
            print("| " + " | ".join(row) + " |")


if __name__ == "__main__":
    main()
