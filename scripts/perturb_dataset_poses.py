#!/usr/bin/env python3
"""Writes a copy of a dataset folder whose poses are perturbed like a robot's (measurement of
pose refinement on real photo sets): every view's pose turns by exactly DEG degrees about a random
axis and its camera centre moves by exactly MM millimetres in a random direction (independent per
view, seeded), the model of fvg/sim/noise.h:
    R_world_from_cam_given = R_world_from_cam_true * Exp(theta a),  C_given = C_true + t d.
The input poses become cam_from_world_true; images/ and masks/ are symbolic links to the input's.

usage: perturb_dataset_poses.py INPUT_DIR OUTPUT_DIR DEG MM SEED
"""
import json
import math
import os
import random
import sys


def unit(rng):
    v = [rng.gauss(0.0, 1.0) for _ in range(3)]
    n = math.sqrt(sum(x * x for x in v))
    return [x / n for x in v]


def quat_to_matrix(w, x, y, z):
    return [[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]]


def matrix_to_quat(r):
    w = math.sqrt(max(0.0, 1 + r[0][0] + r[1][1] + r[2][2])) / 2
    x = math.copysign(math.sqrt(max(0.0, 1 + r[0][0] - r[1][1] - r[2][2])) / 2, r[2][1] - r[1][2])
    y = math.copysign(math.sqrt(max(0.0, 1 - r[0][0] + r[1][1] - r[2][2])) / 2, r[0][2] - r[2][0])
    z = math.copysign(math.sqrt(max(0.0, 1 - r[0][0] - r[1][1] + r[2][2])) / 2, r[1][0] - r[0][1])
    n = math.sqrt(w * w + x * x + y * y + z * z)
    return [w / n, x / n, y / n, z / n]


def mul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def transpose(a):
    return [[a[j][i] for j in range(3)] for i in range(3)]


def apply(a, v):
    return [sum(a[i][k] * v[k] for k in range(3)) for i in range(3)]


def rotation(axis, angle):
    k = [[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]]
    k2 = mul(k, k)
    return [[(i == j) + math.sin(angle) * k[i][j] + (1 - math.cos(angle)) * k2[i][j] for j in range(3)]
            for i in range(3)]


def main():
    if len(sys.argv) != 6:
        sys.exit(__doc__)
    src, dst = sys.argv[1], sys.argv[2]
    deg, mm, seed = float(sys.argv[3]), float(sys.argv[4]), int(sys.argv[5])
    with open(os.path.join(src, "dataset.json")) as f:
        dataset = json.load(f)
    rng = random.Random(seed)
    for view in dataset["views"]:
        pose = view["cam_from_world"]
        view["cam_from_world_true"] = json.loads(json.dumps(pose))
        r = quat_to_matrix(*pose["rotation_wxyz"])
        world_from_cam = transpose(r)
        center = [-x for x in apply(world_from_cam, pose["translation"])]
        axis, direction = unit(rng), unit(rng)
        world_from_cam = mul(world_from_cam, rotation(axis, math.radians(deg)))
        center = [center[k] + mm * 1e-3 * direction[k] for k in range(3)]
        r_given = transpose(world_from_cam)
        view["cam_from_world"] = {"rotation_wxyz": matrix_to_quat(r_given),
                                  "translation": [-x for x in apply(r_given, center)]}
    os.makedirs(dst, exist_ok=True)
    for sub in ("images", "masks"):
        link = os.path.join(dst, sub)
        if os.path.isdir(os.path.join(src, sub)) and not os.path.lexists(link):
            os.symlink(os.path.abspath(os.path.join(src, sub)), link)
    tmp = os.path.join(dst, ".dataset.json.tmp")
    with open(tmp, "w") as f:
        json.dump(dataset, f, indent=1)
    os.replace(tmp, os.path.join(dst, "dataset.json"))


if __name__ == "__main__":
    main()
