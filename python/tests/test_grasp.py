"""Grasp quality against hand-computed values; the planner on a reconstructed sphere."""
import json
import os
import pathlib

import numpy as np
import pytest

import fvg
from conftest import SPHERE_CENTER, SPHERE_RADIUS


def assert_json_close(a, b):
    if isinstance(a, dict):
        assert a.keys() == b.keys()
        for k in a:
            assert_json_close(a[k], b[k])
    elif isinstance(a, list):
        assert len(a) == len(b)
        for x, y in zip(a, b):
            assert_json_close(x, y)
    elif isinstance(a, float):
        assert a == pytest.approx(b, rel=1e-12, abs=1e-12)
    else:
        assert a == b


def circle_grasp(radius, angles_deg):
    a = np.radians(angles_deg)
    positions = np.stack([radius * np.cos(a), radius * np.sin(a), np.zeros_like(a)], axis=1)
    return positions, positions / radius


def test_equilateral_grasp_quality():
    positions, normals = circle_grasp(0.04, [0, 120, 240])
    g = fvg.evaluate_grasp_geometry(positions, normals)
    assert not g.degenerate and g.prism_bounded
    assert g.cei_deg == pytest.approx(0, abs=1e-9) and g.eegi_deg == pytest.approx(0, abs=1e-9)
    # The outer triangle of three tangents to a circle 120 deg apart: area 3 sqrt(3) r^2.
    assert g.prism_area == pytest.approx(3 * np.sqrt(3) * 0.04**2, rel=1e-9)
    assert g.prism_vertices.shape == (3, 3)
    # epsilon needs the object's torque scale (here the circle's radius); without one it is an error.
    with pytest.raises(fvg.Error, match="torque scale"):
        fvg.evaluate_wrench_quality(positions, normals, np.zeros(3))
    w = fvg.evaluate_wrench_quality(positions, normals, np.zeros(3), fvg.WrenchQualityOptions(torque_scale=0.04))
    assert w.force_closure and w.epsilon_l1 > 0 and w.torque_scale == 0.04
    # Tilted normals: CEI is the mean tilt out of the grip plane.
    tilted = normals + np.array([0, 0, np.tan(np.radians(10))])
    tilted /= np.linalg.norm(tilted, axis=1, keepdims=True)
    assert fvg.evaluate_grasp_geometry(positions, tilted).cei_deg == pytest.approx(10, abs=1e-9)
    # All contacts on one side cannot resist every wrench.
    positions, normals = circle_grasp(0.04, [0, 20, 40])
    assert not fvg.evaluate_wrench_quality(positions, normals, np.zeros(3),
                                           fvg.WrenchQualityOptions(torque_scale=0.04)).force_closure


def test_hand_files():
    hand = fvg.make_trifinger_hand()
    assert hand.finger_count() == 3 and hand.total_dof() == 9
    source = pathlib.Path(os.environ.get("FVG_SOURCE_DATASETS", pathlib.Path(__file__).parents[2] / "datasets"))
    from_file = fvg.read_hand_model(source / "hands" / "trifinger.json")
    assert from_file.to_json() == hand.to_json()
    # Through a dict (degrees to radians and back: equal to rounding).
    assert_json_close(fvg.parse_hand_model(hand.to_json()).to_json(), hand.to_json())
    with pytest.raises(fvg.Error, match="missing.json"):
        fvg.read_hand_model(source / "missing.json")


def test_planner_lock_step_on_a_reconstruction(sphere_setup):
    compression = fvg.SphereCompression(sphere_setup.hull, sphere_setup.center, sphere_setup.sphere.radius,
                                        fvg.SphereCompressionOptions(ns=1500, mode="paper"))
    options = fvg.LocalPlannerOptions(min_contact_height=0.01)
    planner = fvg.LocalGraspPlanner(fvg.make_trifinger_hand(), options)
    stream = fvg.snapshots(compression)
    assert planner.initialize(next(stream))
    last = None
    for snapshot in stream:
        if planner.finished():
            break
        planner.update(snapshot)
        last = snapshot
    result = planner.result()
    assert result.status in (fvg.PlannerStatus.CONVERGED, fvg.PlannerStatus.ALL_CANDIDATES_DROPPED), result.message
    assert result.snapshots > 1
    grasp = result.grasp
    assert len(grasp.contacts) == 3
    # The contacts are points of the surface the planner saw last, with their grid indices.
    np.testing.assert_allclose(grasp.positions, last.positions[grasp.indices()], atol=1e-12)
    radii = np.linalg.norm(grasp.positions - SPHERE_CENTER, axis=1)
    assert np.all(np.abs(radii - SPHERE_RADIUS) < 0.1 * SPHERE_RADIUS)
    # Its quality is the quality measure's on those contacts.
    g = fvg.evaluate_grasp_geometry(grasp.positions, grasp.normals)
    assert g.cei_deg == pytest.approx(grasp.geometry.cei_deg, abs=1e-9)
    assert g.prism_area == pytest.approx(grasp.geometry.prism_area, rel=1e-9)
    if grasp.acceptable:
        assert grasp.geometry.cei_deg <= options.max_cei_deg and grasp.geometry.eegi_deg <= options.max_eegi_deg
    # On a sphere every normal is radial: the best grasp is nearly ideal and force-closure.
    assert grasp.wrench.force_closure
    as_json = planner.to_json()
    for key in ("status", "contacts", "cei_deg", "eegi_deg", "prism_area", "epsilon_l1", "force_closure"):
        assert key in as_json
    assert as_json["cei_deg"] == pytest.approx(grasp.geometry.cei_deg)
    json.dumps(as_json)
    # The same contacts evaluated on their own give the planner's figures and torque scale.
    normals = np.zeros((len(last.positions), 3))
    normals[:, 2] = 1.0
    normals[grasp.indices()] = grasp.normals
    again = fvg.evaluate_grasp_on_surface(planner.hand, result.palm.world_from_palm, last, normals, grasp.indices(),
                                          options)
    assert again.geometry.cei_deg == pytest.approx(grasp.geometry.cei_deg, abs=1e-9)
    assert again.geometry.eegi_deg == pytest.approx(grasp.geometry.eegi_deg, abs=1e-9)
    assert again.wrench.torque_scale == pytest.approx(result.torque_scale, rel=1e-12)
    assert again.acceptable == grasp.acceptable
    trajectories = planner.finger_trajectories()
    assert len(trajectories["fingers"]) == 3


def test_planner_option_errors():
    with pytest.raises(fvg.Error):
        fvg.LocalPlannerOptions(max_cei_deg=-1).check()
    assert fvg.LocalPlannerOptions(objective="penalized").objective == fvg.PlannerObjective.PENALIZED
    assert fvg.LocalPlannerOptions().objective == fvg.PlannerObjective.LEXICOGRAPHIC
    assert fvg.LocalPlannerOptions(objective="paper-area").objective == fvg.PlannerObjective.PAPER_AREA
