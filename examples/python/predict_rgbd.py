#!/usr/bin/env python3
"""Predicts a grasp on an RGB-D capture and saves the overlay `xgrasp predict` draws.

    predict_rgbd.py --rgb RGB.png --depth DEPTH.tiff --camera CAMERA.json --out overlay.png
                    [--gripper robotiq_2f_85-urdf]

The capture goes through NumPy arrays, as one from a robot's camera driver would.
"""
import argparse
import math
import sys

import numpy as np
import xgrasp


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rgb", required=True, help="colour image (PNG or JPEG)")
    ap.add_argument("--depth", required=True, help="depth image: float TIFF metres or 16-bit PNG")
    ap.add_argument("--camera", required=True, help="camera JSON (intrinsics, depth_scale, pose)")
    ap.add_argument("--gripper", default="robotiq_2f_85-urdf", help="gripper name or .lua file")
    ap.add_argument("--out", default="overlay.png", help="the overlay PNG to write")
    args = ap.parse_args()

    rgb, depth, intrinsics, table_from_camera = xgrasp.load_rgbd(args.rgb, args.depth, args.camera)
    assert rgb.dtype == np.uint8 and depth.dtype == np.float32
    scene = xgrasp.Scene.from_rgbd(rgb, depth, intrinsics, table_from_camera)
    gripper = xgrasp.Gripper.load(args.gripper)
    prediction = xgrasp.Predictor.load().predict(scene, gripper, top_k=3)
    if not prediction.feasible:
        print("no feasible grasp")
        return 3
    g = prediction.grasps[0]
    print(f"grasp at pixel ({g.u}, {g.v}), angle {math.degrees(g.angle_rad):.1f} deg, "
          f"width {g.width_m * 1000:.1f} mm, score {g.score:.3f}")
    print("table frame:", g.pose_table)
    if g.pose_camera is not None:
        print("camera frame:", g.pose_camera)
    overlay = xgrasp.draw_grasp(scene, gripper, prediction)
    xgrasp.save_png(overlay, args.out)
    print(f"wrote {args.out} ({overlay.shape[1]} x {overlay.shape[0]})")
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except xgrasp.Error as e:
        print(f"predict_rgbd: {e}", file=sys.stderr)
        sys.exit(1)
