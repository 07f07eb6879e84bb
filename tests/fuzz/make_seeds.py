#!/usr/bin/python3
"""Writes the seed corpora of tests/fuzz/corpus/<target>/: small valid inputs of every reader
(and a few near-misses), made here so that they are ours and tiny. Run from anywhere:
    python3 tests/fuzz/make_seeds.py
Needs numpy (for .npy/.npz). The hand seeds are copies of datasets/hands/*.json."""
import io
import json
import math
import os
import shutil
import struct
import zipfile
import zlib

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
CORPUS = os.path.join(HERE, "corpus")


def put(target, name, data):
    folder = os.path.join(CORPUS, target)
    os.makedirs(folder, exist_ok=True)
    with open(os.path.join(folder, name), "wb") as f:
        f.write(data.encode() if isinstance(data, str) else data)


def look_at_rows(eye):
    """cam_from_world rotation rows and translation for a camera at eye looking at the origin."""
    z = -np.asarray(eye, float)
    z /= np.linalg.norm(z)
    up = np.array([0.0, 0.0, 1.0]) if abs(z[2]) < 0.99 else np.array([0.0, 1.0, 0.0])
    y = -(up - up.dot(z) * z)
    y /= np.linalg.norm(y)
    x = np.cross(y, z)
    r = np.stack([x, y, z])
    return r, -r.dot(eye)


def quaternion(r):
    """w, x, y, z of a rotation matrix (Shepperd: the largest of the four first)."""
    t = np.trace(r)
    if t > 0:
        w = math.sqrt(1 + t) / 2
        return [w, (r[2, 1] - r[1, 2]) / (4 * w), (r[0, 2] - r[2, 0]) / (4 * w), (r[1, 0] - r[0, 1]) / (4 * w)]
    i = int(np.argmax(np.diag(r)))
    j, k = (i + 1) % 3, (i + 2) % 3
    v = math.sqrt(1 + r[i, i] - r[j, j] - r[k, k]) / 2
    q = [0.0, 0.0, 0.0, 0.0]
    q[0] = (r[k, j] - r[j, k]) / (4 * v)
    q[1 + i] = v
    q[1 + j] = (r[j, i] + r[i, j]) / (4 * v)
    q[1 + k] = (r[k, i] + r[i, k]) / (4 * v)
    return q


EYES = [(0.0, -0.3, 0.3), (0.3, 0.0, 0.3)]

# ---- dataset.json ----
views = []
for i, eye in enumerate(EYES):
    r, t = look_at_rows(np.array(eye))
    views.append({"name": "view_%03d" % i, "image": "images/view_%03d.png" % i,
                  "camera": {"width": 64, "height": 48, "fx": 80, "fy": 80, "cx": 31.5, "cy": 23.5,
                             "distortion": [0.01, 0, 0, 0, 0]},
                  "cam_from_world": {"rotation_wxyz": quaternion(r), "translation": list(t)}})
views[0]["mask"] = "masks/view_000.png"
views[0]["cam_from_world_true"] = views[0]["cam_from_world"]
dataset = {"format": "fvg-dataset", "version": 1, "units": "m", "views": views,
           "ground_truth": {"mesh": "object.ply"}, "source": {"format": "seed"}}
put("dataset_json", "two_views.json", json.dumps(dataset, indent=1))
put("dataset_json", "minimal.json", json.dumps({"format": "fvg-dataset", "version": 1, "views": views[1:]}))
bad = json.loads(json.dumps(dataset))
bad["views"][1]["name"] = "../x"
put("dataset_json", "escaping_name.json", json.dumps(bad))

# ---- meshes: a tetrahedron and a cube in every format ----
cube_v = [(x, y, z) for z in (0, 1) for y in (0, 1) for x in (0, 1)]
cube_f = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
tet_v = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)]
tet_f = [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)]


def ply_ascii(v, f):
    s = "ply\nformat ascii 1.0\ncomment seed\nelement vertex %d\nproperty float x\nproperty float y\nproperty float z\n" % len(v)
    s += "element face %d\nproperty list uchar int vertex_indices\nend_header\n" % len(f)
    s += "".join("%g %g %g\n" % p for p in v) + "".join("%d %s\n" % (len(x), " ".join(map(str, x))) for x in f)
    return s


def ply_binary(v, f):
    s = ("ply\nformat binary_little_endian 1.0\nelement vertex %d\nproperty double x\nproperty double y\n"
         "property double z\nelement face %d\nproperty list uchar int vertex_indices\nend_header\n" % (len(v), len(f))).encode()
    s += b"".join(struct.pack("<3d", *p) for p in v)
    s += b"".join(struct.pack("<B%di" % len(x), len(x), *x) for x in f)
    return s


def triangles(f):
    return [t for x in f for t in [(x[0], x[k], x[k + 1]) for k in range(1, len(x) - 1)]]


put("mesh_ply", "cube_ascii.ply", ply_ascii(cube_v, cube_f))
put("mesh_ply", "tet_binary.ply", ply_binary(tet_v, tet_f))
put("mesh_obj", "cube.obj", "# seed\n" + "".join("v %g %g %g\n" % p for p in cube_v) +
    "".join("f %s\n" % " ".join(str(i + 1) for i in x) for x in cube_f))
put("mesh_obj", "tet_normals.obj", "".join("v %g %g %g\n" % p for p in tet_v) + "vn 0 0 1\n" +
    "".join("f %s\n" % " ".join("%d//1" % (i + 1) for i in x) for x in tet_f))
put("mesh_off", "cube.off", "OFF\n# seed\n%d %d 0\n" % (len(cube_v), len(cube_f)) + "".join("%g %g %g\n" % p for p in cube_v) +
    "".join("%d %s\n" % (len(x), " ".join(map(str, x))) for x in cube_f))
put("mesh_off", "tet_colour.off", "COFF\n4 4 0\n" + "".join("%g %g %g 255 0 0 255\n" % p for p in tet_v) +
    "".join("3 %d %d %d\n" % x for x in tet_f))


def stl_ascii(v, f):
    s = "solid seed\n"
    for a, b, c in triangles(f):
        s += " facet normal 0 0 0\n  outer loop\n" + "".join("   vertex %g %g %g\n" % v[i] for i in (a, b, c))
        s += "  endloop\n endfacet\n"
    return s + "endsolid seed\n"


def stl_binary(v, f):
    t = triangles(f)
    s = b"binary seed".ljust(80, b" ") + struct.pack("<I", len(t))
    for tri in t:
        s += struct.pack("<3f", 0, 0, 0) + b"".join(struct.pack("<3f", *v[i]) for i in tri) + b"\0\0"
    return s


put("mesh_stl", "tet_ascii.stl", stl_ascii(tet_v, tet_f))
put("mesh_stl", "cube_binary.stl", stl_binary(cube_v, cube_f))

# ---- point-cloud PLY (fvg-reconstruct's surface.ply layout: grid 2 => 24 points) ----
n = 2
points = []
for k in range(6 * n * n):
    d = np.array([math.cos(k), math.sin(k), math.cos(3 * k)])
    d /= np.linalg.norm(d)
    points.append(0.05 * d)
s = ("ply\nformat binary_little_endian 1.0\nelement vertex %d\nproperty double x\nproperty double y\nproperty double z\n"
     "property double nx\nproperty double ny\nproperty double nz\nproperty int grid_index\nproperty int grid_resolution\n"
     "property int state\nend_header\n" % len(points)).encode()
for k, p in enumerate(points):
    s += struct.pack("<6d3i", *p, *(p / 0.05), k, n, 2)
put("point_cloud_ply", "grid_surface.ply", s)
put("point_cloud_ply", "ascii_points.ply", "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
    "property float z\nproperty uchar state\nelement face 0\nproperty list uchar int vertex_indices\nend_header\n"
    "0 0 0 2\n1 0 0 2\n0 1 0 2\n0 0 1 3\n")

# ---- .npy / .npz ----
def npy(array, fortran=False):
    buffer = io.BytesIO()
    np.save(buffer, np.asfortranarray(array) if fortran else array)
    return buffer.getvalue()


put("npy", "f8_4x4.npy", npy(np.arange(16, dtype="<f8").reshape(4, 4)))
put("npy", "f4_fortran.npy", npy(np.arange(6, dtype="<f4").reshape(2, 3), fortran=True))
put("npy", "scalar.npy", npy(np.array(3.5)))
K = np.array([[800.0, 0, 399.5], [0, 800, 299.5], [0, 0, 1]])
buffer = io.BytesIO()
with zipfile.ZipFile(buffer, "w", zipfile.ZIP_STORED) as z:
    for i, eye in enumerate(EYES):
        r, t = look_at_rows(1000 * np.array(eye))
        world = np.eye(4)
        world[:3] = K.dot(np.hstack([r, t[:, None]]))
        z.writestr("world_mat_%d.npy" % i, npy(world))
        z.writestr("scale_mat_%d.npy" % i, npy(np.diag([100.0, 100, 100, 1])))
        z.writestr("camera_mat_%d.npy" % i, npy(np.diag([2 / 1600, 2 / 1200, 1, 1])))
put("npz", "cameras_sphere.npz", buffer.getvalue())

# ---- Middlebury par ----
lines = ["2"]
for i, eye in enumerate(EYES):
    r, t = look_at_rows(np.array(eye))
    values = list(K.flatten()) + list(r.flatten()) + list(t)
    lines.append("dinoSR%04d.png " % (i + 1) + " ".join("%.9g" % v for v in values))
put("middlebury", "two_views_par.txt", "\n".join(lines) + "\n")

# ---- COLMAP text: cameras.txt NUL images.txt ----
cameras = ("# Camera list\n1 PINHOLE 64 48 80 80 32 24\n2 OPENCV 64 48 80 81 32 24 0.01 0 0 0\n"
           "3 SIMPLE_RADIAL 64 48 80 32 24 0.02\n")
images = "# Image list\n"
for i, (eye, name) in enumerate(zip(EYES + [(0.0, 0.3, 0.3)], ["a.png", "b.png", "sub/c.png"])):
    r, t = look_at_rows(np.array(eye))
    q = quaternion(r)
    images += "%d %s %s %d %s\n" % (i + 1, " ".join("%.9g" % v for v in q), " ".join("%.9g" % v for v in t), i + 1, name)
    images += "10.5 20.5 -1 30 40 7\n" if i == 0 else "\n"
put("colmap_text", "three_images.txt", cameras + "\0" + images)

# ---- COLMAP binary: uint32 length of cameras.bin, cameras.bin, images.bin ----
def colmap_binary(points_for_first):
    cams = struct.pack("<Q", 2)
    cams += struct.pack("<iiQQ", 7, 1, 64, 48) + struct.pack("<4d", 80, 81, 32, 24)        # PINHOLE
    cams += struct.pack("<iiQQ", 3, 4, 64, 48) + struct.pack("<8d", 80, 80, 32, 24, -0.1, 0.01, 0.001, -0.002)  # OPENCV
    imgs = struct.pack("<Q", 3)
    for i, (eye, name, cam) in enumerate(zip(EYES + [(0.0, 0.3, 0.3)], ["a.png", "b.png", "sub/c.png"], [7, 3, 7])):
        r, t = look_at_rows(np.array(eye))
        q = quaternion(r)
        points = points_for_first if i == 0 else 0
        imgs += struct.pack("<i", i + 1) + struct.pack("<7d", *q, *t) + struct.pack("<i", cam)
        imgs += name.encode() + b"\0" + struct.pack("<Q", points)
        for k in range(points):
            imgs += struct.pack("<ddq", 10.5 + k, 20.5, -1 if k == 0 else 42)
    return struct.pack("<I", len(cams)) + cams + imgs
put("colmap_binary", "three_images.bin", colmap_binary(2))
put("colmap_binary", "no_points.bin", colmap_binary(0))

# ---- NeRF transforms ----
frames = []
for i, eye in enumerate(EYES):
    r, t = look_at_rows(np.array(eye))
    world_from_cam_gl = np.eye(4)
    world_from_cam_gl[:3, :3] = r.T.dot(np.diag([1, -1, -1]))
    world_from_cam_gl[:3, 3] = eye
    frames.append({"file_path": "./train/r_%d" % i, "rotation": 0.0, "transform_matrix": world_from_cam_gl.tolist()})
put("nerf", "transforms_train.json", json.dumps({"camera_angle_x": 0.6911112070083618, "frames": frames}, indent=1))
put("nerf", "instant_ngp.json", json.dumps({"fl_x": 80, "fl_y": 80, "cx": 32, "cy": 24, "frames": frames[:1]}))

# ---- P matrices ----
rows = []
for eye, name in zip(EYES, ["a", "b.jpg"]):
    r, t = look_at_rows(np.array(eye))
    P = K.dot(np.hstack([r, t[:, None]]))
    rows.append(name + " " + " ".join("%.12g" % v for v in P.flatten()))
put("p_matrices", "list.txt", "\n".join(rows) + "\n")
put("p_matrices", "vgg_contour.txt", "CONTOUR\n" + "\n".join(" ".join("%.12g" % v for v in row) for row in P) + "\n")

# ---- hand JSON: the bundled hands ----
os.makedirs(os.path.join(CORPUS, "hand_json"), exist_ok=True)
for name in sorted(os.listdir(os.path.join(ROOT, "datasets", "hands"))):
    if name.endswith(".json"):
        shutil.copy(os.path.join(ROOT, "datasets", "hands", name), os.path.join(CORPUS, "hand_json", name))

# ---- PNG masks ----
def png(width, height, colour_type, depth, rows):
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)
    raw = b"".join(b"\0" + row for row in rows)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, depth, colour_type, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))


disk = [bytes(255 if (x - 8) ** 2 + (y - 6) ** 2 < 20 else 0 for x in range(16)) for y in range(12)]
put("png_mask", "disk_grey.png", png(16, 12, 0, 8, disk))
put("png_mask", "disk_rgba.png", png(16, 12, 6, 8, [bytes(v for p in row for v in (0, 0, 0, p)) for row in disk]))
put("png_mask", "disk_16bit.png", png(16, 12, 0, 16, [bytes(v for p in row for v in (p, p)) for row in disk]))
put("png_mask", "bits.png", png(16, 12, 0, 1, [bytes([0b10101010, 0b01010101]) for _ in range(12)]))
print("seeds written to", CORPUS)
