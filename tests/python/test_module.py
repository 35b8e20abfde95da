#!/usr/bin/env python3
"""The Python module over the real libraries: arrays in and out, the rule agrees with the
predictor, the atlas keeps M ⊆ P, errors are xgrasp.Error, and threads sharing a Predictor, a
Gripper and a Scene get what serial calls get (ctest python.module)."""
import math
import os
import tempfile
import threading

import numpy as np
import xgrasp


def expect(cond, what):
    if not cond:
        raise AssertionError(what)


def main():
    expect(xgrasp.version().count(".") == 2, xgrasp.version())
    g = xgrasp.Gripper.load("robotiq_3f")
    expect(g.fingers == 3 and g.name == "robotiq_3f", (g.fingers, g.name))
    atlas = g.atlas()
    expect(atlas.dtype == np.uint8 and atlas.shape[:3] == (72, 12, 2), atlas.shape)
    masks, paths = atlas[:, :, 0] > 0, atlas[:, :, 1] > 0
    expect(not np.any(masks & ~paths), "a mask pixel lies outside its path")
    expect(np.array_equal(masks[:, 0], paths[:, 0]), "P(i, 0) != M(i, 0)")
    expect(masks.sum() > 0, "empty atlas")
    sheet = g.atlas_sheet()
    expect(sheet.ndim == 3 and sheet.shape[2] == 3, sheet.shape)

    scene = xgrasp.Scene.synthetic(11)
    expect(scene.has_ground_truth and scene.rows == 224, "synthetic scene")
    rgb, height = scene.rgb(), scene.height()
    expect(rgb.shape == (224, 224, 3) and height.dtype == np.float32, (rgb.shape, height.dtype))
    expect(height.max() > 0.005, "no object on the synthetic scene")

    p = xgrasp.Predictor.load("truth").predict(scene, g, top_k=3)
    expect(p.feasible and 1 <= len(p.grasps) <= 3, "truth predicted nothing")
    for grasp in p.grasps:
        rule = xgrasp.check_grasp(scene, g, grasp)
        expect(rule.feasible and rule.target > 0, "a truth grasp fails the rule")
        x = (grasp.u - (scene.cols - 1) / 2) * scene.metres_per_pixel
        expect(abs(grasp.pose_table["position_m"][0] - x) < 1e-6, "pose x is not the pixel's")
        expect(abs(grasp.pose_table["closing"][0] - math.cos(grasp.angle_rad)) < 1e-9, "closing")
        expect(grasp.pose_camera is not None, "no camera pose on a camera scene")

    # The default predictor through NumPy arrays: a flat table seen from 0.5 m.
    rgb = np.full((48, 64, 3), 120, np.uint8)
    depth = np.full((48, 64), 0.5, np.float32)
    down = np.array([[1, 0, 0, 0], [0, -1, 0, 0], [0, 0, -1, 0.5], [0, 0, 0, 1]], float)
    flat = xgrasp.Scene.from_rgbd(rgb, depth, (60, 60, 31.5, 23.5), down)
    expect(flat.has_camera and flat.height().max() < 0.002, "flat table")
    expect(flat.workspace["method"] == "default" and flat.rows == 224, flat.workspace)
    # The workspace: a size asked, or fitted to the table the camera sees (0.53 x 0.40 m).
    sized = xgrasp.Scene.from_rgbd(rgb, depth, (60, 60, 31.5, 23.5), down, size_m=(0.3, 0.15))
    expect(sized.cols == 200 and sized.rows == 100 and sized.workspace["method"] == "size",
           (sized.cols, sized.rows, sized.workspace))
    auto = xgrasp.Scene.from_rgbd(rgb, depth, (60, 60, 31.5, 23.5), down, workspace="auto")
    expect(auto.workspace["method"] == "auto" and abs(auto.workspace["size_m"][0] - 0.533) < 0.02
           and abs(auto.workspace["size_m"][1] - 0.4) < 0.02, auto.workspace)
    # Two posed views of the table fuse into one scene; a view without its pose is refused.
    view = (rgb, depth, (60, 60, 31.5, 23.5), down)
    fused = xgrasp.Scene.from_views([view, view], workspace="auto")
    expect(fused.workspace["views"] == 2 and fused.cols == auto.cols, fused.workspace)
    try:
        xgrasp.Scene.from_views([view, (rgb, depth, (60, 60, 31.5, 23.5), None)])
        raise AssertionError("no error")
    except xgrasp.Error as e:
        expect("views without world_from_camera cannot be fused" in str(e), str(e))

    search = xgrasp.Predictor.load().predict(scene, g)
    expect(search.method == "search" and search.heatmap.shape == (224, 224), search.method)
    if search.feasible:
        lift = search.grasps[0].lift_confidence
        expect(0 <= lift <= 1, "lift_confidence %s" % lift)
        overlay = xgrasp.draw_grasp(scene, g, search)
        expect(overlay.shape[2] == 3 and overlay.shape[1] == 4 * 224, overlay.shape)
        with tempfile.TemporaryDirectory() as d:
            xgrasp.save_png(overlay, os.path.join(d, "o.png"))
            with open(os.path.join(d, "o.png"), "rb") as f:
                expect(f.read(8) == b"\x89PNG\r\n\x1a\n", "not a PNG")

    for bad in (lambda: xgrasp.Gripper.load("no_such_gripper"),
                lambda: xgrasp.Scene.from_rgbd(rgb, depth[:10], (60, 60, 31.5, 23.5)),
                lambda: xgrasp.Scene.from_rgbd(rgb[:, :, 0], depth, (60, 60, 31.5, 23.5)),
                lambda: xgrasp.Predictor.load("magic")):
        try:
            bad()
            raise AssertionError("no error")
        except xgrasp.Error as e:
            expect(str(e), "empty message")
    threads_match_serial()
    print("test_module: ok")


def outcome(predictor, scene, gripper):
    """What one predict call gives: the grasps and the rule's count at the best one."""
    p = predictor.predict(scene, gripper, top_k=3)
    grasps = [(g.u, g.v, g.angle_index, g.width_index, g.score) for g in p.grasps]
    rule = xgrasp.check_grasp(scene, gripper, p.grasps[0]).feasible_actions if p.feasible else -1
    return p.feasible, grasps, rule


def threads_match_serial():
    """8 threads (the GIL released in the calls), each loading its own gripper and scene, over one
    shared Predictor, and all of them also with one shared Gripper (its atlas built by whichever
    thread comes first) on one shared Scene: every result equals the serial call's."""
    names = ["wsg50", "robotiq_3f", "franka", "barrett", "kinova_kg3", "dh3", "2f-v1",
             "robotiq_2f_85-urdf"]
    predictor = xgrasp.Predictor.load()
    serial = [outcome(predictor, xgrasp.Scene.synthetic(300 + t), xgrasp.Gripper.load(n))
              for t, n in enumerate(names)]
    shared_scene = xgrasp.Scene.synthetic(290)
    shared_serial = outcome(predictor, shared_scene, xgrasp.Gripper.load("robotiq_3f"))
    expect(shared_serial[0], "no feasible grasp on the shared scene")
    shared_gripper = xgrasp.Gripper.load("robotiq_3f")
    own, shared, errors = [None] * len(names), [None] * len(names), []

    def work(t):
        try:
            own[t] = outcome(predictor, xgrasp.Scene.synthetic(300 + t),
                             xgrasp.Gripper.load(names[t]))
            shared[t] = outcome(predictor, shared_scene, shared_gripper)
        except Exception as e:  # reported below, with the thread's gripper
            errors.append("%s: %r" % (names[t], e))

    threads = [threading.Thread(target=work, args=(t,)) for t in range(len(names))]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    expect(not errors, errors)
    for t, name in enumerate(names):
        expect(own[t] == serial[t], "%s: %r in a thread, %r serially" % (name, own[t], serial[t]))
        expect(shared[t] == shared_serial,
               "thread %d on the shared scene: %r, serially %r" % (t, shared[t], shared_serial))


if __name__ == "__main__":
    main()
