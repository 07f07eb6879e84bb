"""Sphere compression (both modes, stepping, snapshots) against the analytic sphere and the app."""
import numpy as np
import pytest

import fvg
from conftest import SPHERE_CENTER, SPHERE_RADIUS, app_error, pixel_equivalent, read_json, run_app

NS = 1500


def fixed(snapshot):
    return snapshot.states == int(fvg.PointState.FIXED)


def upper(points):
    return points[:, 2] > SPHERE_CENTER[2] + 0.2 * SPHERE_RADIUS  # seen by several views, away from the table


def test_setup_finds_the_sphere(sphere_setup):
    assert np.linalg.norm(sphere_setup.center - SPHERE_CENTER) < 0.002
    assert SPHERE_RADIUS < sphere_setup.sphere.radius < 2 * SPHERE_RADIUS
    assert sphere_setup.centroids.shape == (13, 2)
    assert sphere_setup.hull.num_views() == 13
    # The hull test against the analytic sphere: inside points in, far points out.
    inside = SPHERE_CENTER + 0.9 * SPHERE_RADIUS * np.eye(3)
    outside = SPHERE_CENTER + 1.5 * SPHERE_RADIUS * np.eye(3)
    assert sphere_setup.hull.contains(inside).all()
    assert not sphere_setup.hull.contains(outside).any()


@pytest.mark.parametrize("mode", ["sphere", "sphere-paper"])
def test_compression_reaches_the_sphere(sphere_setup, mode):
    options = fvg.SphereCompressionOptions(ns=NS, mode=mode)
    snapshot, summary = fvg.compress_sphere(sphere_setup.hull, sphere_setup.center, sphere_setup.sphere.radius, options)
    assert summary.finished() and snapshot.final
    assert summary.points_fixed + summary.points_lost == summary.points_total == len(snapshot)
    assert summary.points_fixed == summary.points_total
    points = snapshot.positions[fixed(snapshot)]
    radii = np.linalg.norm(points - SPHERE_CENTER, axis=1)
    pixel = pixel_equivalent(sphere_setup, SPHERE_CENTER)
    # A visual hull contains the object; on top, seen by many views, it hugs it.
    assert radii.min() > SPHERE_RADIUS - 1.5 * pixel
    assert np.median(radii[upper(points)]) < SPHERE_RADIUS + 2 * pixel
    # Normals point outward.
    normals = snapshot.normals[fixed(snapshot)]
    assert np.all(np.einsum("ij,ij->i", normals, points - snapshot.center) > 0)


def test_fast_mode_reaches_the_paper_surface(sphere_setup):
    args = (sphere_setup.hull, sphere_setup.center, sphere_setup.sphere.radius)
    fast, _ = fvg.compress_sphere(*args, fvg.SphereCompressionOptions(ns=NS, mode="fast"))
    paper, _ = fvg.compress_sphere(*args, fvg.SphereCompressionOptions(ns=NS, mode="paper"))
    both = fixed(fast) & fixed(paper)
    assert both.mean() > 0.99
    gap = np.linalg.norm(fast.positions[both] - paper.positions[both], axis=1)
    # Both are within tolerance_px (0.5) of the hull boundary along each ray.
    assert gap.max() < 1.5 * pixel_equivalent(sphere_setup, SPHERE_CENTER)


def test_stepping_and_snapshots(sphere_setup):
    compression = fvg.SphereCompression(sphere_setup.hull, sphere_setup.center, sphere_setup.sphere.radius,
                                        fvg.SphereCompressionOptions(ns=NS, mode="paper"))
    previous = None
    iterations = []
    for snapshot in fvg.snapshots(compression):
        iterations.append(snapshot.iteration)
        if previous is not None:
            was_fixed = fixed(previous)
            assert np.all(fixed(snapshot)[was_fixed])  # a fixed point stays fixed, where it is
            np.testing.assert_array_equal(snapshot.positions[was_fixed], previous.positions[was_fixed])
            d_prev = np.linalg.norm(previous.positions - snapshot.center, axis=1)
            d_now = np.linalg.norm(snapshot.positions - snapshot.center, axis=1)
            assert np.all(d_now <= d_prev + 1e-12)  # points only move toward the centre
        previous = snapshot
    assert iterations == list(range(len(iterations))) and len(iterations) > 5
    assert previous.final and compression.done()
    assert compression.summary.iterations == iterations[-1]
    # The same as running to the end in one call (deterministic).
    final, _ = fvg.compress_sphere(sphere_setup.hull, sphere_setup.center, sphere_setup.sphere.radius,
                                   fvg.SphereCompressionOptions(ns=NS, mode="paper"))
    np.testing.assert_array_equal(final.positions, previous.positions)


def test_run_with_a_callback_and_views_without_copies(sphere_setup):
    compression = fvg.SphereCompression(sphere_setup.hull, sphere_setup.center, sphere_setup.sphere.radius,
                                        fvg.SphereCompressionOptions(ns=NS, rays_per_step=2000))
    seen = []
    summary = compression.run(lambda s: seen.append(s))
    assert [s.iteration for s in seen] == list(range(summary.iterations + 1))
    assert seen[-1].final and not seen[0].final
    last = seen[-1]
    positions = last.positions
    assert positions.__array_interface__["data"][0] == last.positions.__array_interface__["data"][0]
    assert not positions.flags.writeable
    del seen, last
    assert np.isfinite(positions).all()  # the array keeps its snapshot alive


def test_python_matches_fvg_reconstruct(sphere_dir, sphere_setup, tmp_path):
    out = tmp_path / "recon"
    run_app("fvg-reconstruct", "--dataset", sphere_dir, "--method", "sphere", "--ns", NS, "--out", out, "--quiet")
    summary = read_json(out / "summary.json")
    snapshot, py_summary = fvg.compress_sphere(sphere_setup.hull, sphere_setup.center, sphere_setup.sphere.radius,
                                               fvg.SphereCompressionOptions(ns=NS))
    assert summary["points_fixed"] == py_summary.points_fixed
    np.testing.assert_allclose(summary["center"], sphere_setup.center, atol=1e-12)
    app_surface = fvg.read_surface_ply(out / "surface.ply", sphere_setup.center)
    np.testing.assert_array_equal(app_surface.states, snapshot.states)
    np.testing.assert_allclose(app_surface.positions, snapshot.positions, atol=1e-6)
    # And through the Python writer.
    fvg.write_surface_ply(tmp_path / "surface.ply", snapshot)
    back = fvg.read_surface_ply(tmp_path / "surface.ply", sphere_setup.center)
    np.testing.assert_allclose(back.positions[fixed(snapshot)], snapshot.positions[fixed(snapshot)], atol=1e-6)
    assert back.topology.grid_resolution == snapshot.topology.grid_resolution


def test_option_errors_are_the_apps(sphere_dir, sphere_setup, tmp_path):
    options = fvg.SphereCompressionOptions(tolerance_px=-1)
    with pytest.raises(fvg.Error) as error:
        fvg.SphereCompression(sphere_setup.hull, sphere_setup.center, sphere_setup.sphere.radius, options)
    assert str(error.value) == app_error("fvg-reconstruct", "--dataset", sphere_dir, "--tolerance-px", -1,
                                         "--out", tmp_path / "o", exit_code=2)
    with pytest.raises(fvg.Error, match="nope"):
        fvg.CompressionMode("nope")
    with pytest.raises(TypeError):  # a string that names no mode does not convert
        fvg.SphereCompressionOptions(mode="nope")
    assert fvg.SphereCompressionOptions(mode="paper").mode == fvg.CompressionMode.PAPER
