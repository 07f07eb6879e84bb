"""Shared fixtures: the apps (FVG_BIN_DIR) and small datasets rendered by fvg-render."""
import json
import os
import pathlib
import shlex
import subprocess

import numpy as np
import pytest

import fvg

SPHERE_RADIUS = 0.05  # fvg-render's built-in "sphere": radius 5 cm, resting on the table z = 0
SPHERE_CENTER = np.array([0.0, 0.0, 0.05])


def bin_dir():
    path = os.environ.get("FVG_BIN_DIR")
    if not path or not pathlib.Path(path, "fvg-render").exists():
        pytest.fail("FVG_BIN_DIR must name the folder holding the built fvg-<stage> apps (CTest sets it)")
    return pathlib.Path(path)


def run_app(name, *args, check=True):
    """Runs build/bin/<name> with the arguments; returns the CompletedProcess (text)."""
    command = [str(bin_dir() / name), *map(str, args)]
    result = subprocess.run(command, capture_output=True, text=True)
    if check and result.returncode != 0:
        pytest.fail(f"{shlex.join(command)} failed ({result.returncode}): {result.stderr}")
    return result


def app_error(name, *args, exit_code=1):
    """The one-line reason an app gives for a failure (its stderr without 'name: error: ').

    exit_code 2 is a bad command line (docs/robustness.md): the line then ends with
    ' (see --help)', which is the app's and not part of the reason.
    """
    result = run_app(name, *args, "--quiet", check=False)
    assert result.returncode == exit_code, result.stderr
    line = result.stderr.strip().splitlines()[-1]
    prefix = f"{name}: error: "
    assert line.startswith(prefix), line
    reason = line[len(prefix):]
    if exit_code == 2:
        suffix = " (see --help)"
        assert reason.endswith(suffix), line
        reason = reason[:-len(suffix)]
    return reason


@pytest.fixture(scope="session")
def sphere_dir(tmp_path_factory):
    """The built-in sphere, the paper's 13 stations, 200 x 150 images (fx 250): small and quick."""
    out = tmp_path_factory.mktemp("datasets") / "sphere"
    run_app("fvg-render", "--object", "sphere", "--width", 200, "--height", 150, "--fx", 250, "--out", out, "--quiet")
    return out


@pytest.fixture(scope="session")
def sphere_dataset(sphere_dir):
    return fvg.read_dataset(sphere_dir)


@pytest.fixture(scope="session")
def sphere_setup(sphere_dataset):
    return fvg.prepare_sphere_setup(sphere_dataset)


@pytest.fixture(scope="session")
def truth_mesh(sphere_dataset):
    return fvg.read_mesh(sphere_dataset.ground_truth_mesh_path())


def pixel_equivalent(setup, point):
    """Metres per pixel at `point` in the view that sees it largest (the finest view)."""
    return min(np.linalg.norm(c.center() - point) / c.intrinsics.fx for c in setup.cameras)


def read_json(path):
    with open(path) as f:
        return json.load(f)
