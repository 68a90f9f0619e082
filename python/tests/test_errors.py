"""Every bad shape, dtype, NaN and missing file is an exception carrying a message that names the
argument (ValueError) or the file (OSError); the help text names every argument with its unit."""
import numpy as np
import pytest

import csqmi
from conftest import FR078, SEQUENCE


@pytest.fixture(scope="module")
def m():
    return csqmi.map_sequence(str(SEQUENCE))


BAD_POINTS = [
    (np.zeros((4, 2)), r"points: expected shape \(N, 3\), got \(4, 2\)"),
    (np.zeros(3), r"points: expected shape \(N, 3\), got \(3,\)"),
    (np.zeros((2, 3, 1)), r"points: expected shape \(N, 3\), got \(2, 3, 1\)"),
    (np.zeros((2, 3), dtype=complex), "points: expected real numbers, got dtype complex128"),
    (np.array([["a", "b", "c"]]), "points: expected real numbers, got dtype <U1"),
    (np.zeros((2, 3), dtype=bool), "points: expected real numbers, got dtype bool"),
    (np.array([[0.0, 0.0, 0.0], [np.nan, 0.0, 0.0]]), "points: row 1 is not finite"),
    (np.array([[0.0, np.inf, 0.0]]), "points: row 0 is not finite"),
    ("not an array", "points: expected real numbers"),
]


@pytest.mark.parametrize("query", ["probability", "log_odds", "is_known"])
@pytest.mark.parametrize("points, message", BAD_POINTS)
def test_bad_query_points(m, query, points, message):
    with pytest.raises(ValueError, match=message):
        getattr(m, query)(points)


def test_good_query_dtypes_agree(m):
    c = m.occupied_centers()[:100]
    p = m.probability(c)
    np.testing.assert_array_equal(m.probability(c.astype(np.float32).astype(np.float64)),
                                  m.probability(np.asfortranarray(c.astype(np.float32))))
    np.testing.assert_array_equal(m.probability(c[::1]), p)
    np.testing.assert_array_equal(m.probability(np.zeros((0, 3))), np.zeros(0))
    assert (m.probability((c * 1000).astype(np.int64)) == 0.5).all()  # int points, far away


def test_bad_integrate_arguments():
    e = csqmi.OccupancyMap(0.1)
    with pytest.raises(ValueError, match=r"points: expected shape \(N, 3\)"):
        e.integrate(np.zeros((5, 4), dtype=np.float32), (0, 0, 0))
    with pytest.raises(ValueError, match="points: expected real numbers"):
        e.integrate(np.zeros((5, 3), dtype=complex), (0, 0, 0))
    with pytest.raises(ValueError, match=r"origin: expected \(x, y, z\)"):
        e.integrate(np.zeros((5, 3)), (0, 0))
    with pytest.raises(ValueError, match="origin: must be finite"):
        e.integrate(np.zeros((5, 3)), (0, np.nan, 0))
    with pytest.raises(ValueError, match="max_range_m"):
        e.integrate(np.zeros((5, 3)), (0, 0, 0), max_range_m=-3)
    with pytest.raises(ValueError, match="outside the map's key range"):
        e.integrate(np.array([[1e9, 0, 0]]), (0, 0, 0), max_range_m=-1)
    assert e.num_known == 0  # a rejected scan leaves the map unchanged
    with pytest.raises(ValueError, match="resolution"):
        csqmi.OccupancyMap(0.0)


def test_missing_and_bad_files(tmp_path):
    with pytest.raises(OSError, match="/nonexistent/m.csqmi"):
        csqmi.load_map("/nonexistent/m.csqmi")
    with pytest.raises(OSError, match="/nonexistent/m.bt"):
        csqmi.load_map("/nonexistent/m.bt")
    bad = tmp_path / "bad.csqmi"
    bad.write_bytes(b"CSQMIMAP garbage")
    with pytest.raises(ValueError, match="bad.csqmi"):
        csqmi.load_map(str(bad))
    with pytest.raises(OSError, match="/nonexistent_dir"):
        csqmi.map_sequence("/nonexistent_dir")
    with pytest.raises(OSError, match="/nonexistent/w.bt"):
        csqmi.World("/nonexistent/w.bt")
    with pytest.raises(OSError, match="/nonexistent/w.bt"):
        csqmi.explore("/nonexistent/w.bt", start=(0, 0, 0.5, 0))
    m = csqmi.OccupancyMap(0.1)
    with pytest.raises(OSError, match="/nonexistent_dir/m.csqmi"):
        m.save("/nonexistent_dir/m.csqmi")
    with pytest.raises((OSError, ValueError), match="/nonexistent_dir/m.bt"):
        m.export_bt("/nonexistent_dir/m.bt")


def test_bad_beam_arguments():
    with pytest.raises(ValueError, match=r"lengths differ \(2 and 1\)"):
        csqmi.beam_information([1.0, 2.0], [0.5], 0.03, 4.5)
    with pytest.raises(ValueError, match="ranges: element 1 is not finite"):
        csqmi.beam_information([1.0, np.nan], [0.5, 0.5], 0.03, 4.5)
    with pytest.raises(ValueError, match=r"occupancy: element 0 is outside \[0, 1\]"):
        csqmi.beam_information([1.0], [1.5], 0.03, 4.5)
    with pytest.raises(ValueError, match="smaller than the one before"):
        csqmi.beam_information([2.0, 1.0], [0.5, 0.5], 0.03, 4.5)
    with pytest.raises(ValueError, match="ranges: expected a 1-D array"):
        csqmi.beam_information(np.zeros((2, 2)), [0.5, 0.5], 0.03, 4.5)
    with pytest.raises(ValueError, match="ranges: no cells"):
        csqmi.beam_information([], [], 0.03, 4.5)
    with pytest.raises(ValueError, match="sigma"):
        csqmi.beam_information([1.0], [0.5], -0.03, 4.5)
    with pytest.raises(ValueError, match="method: 'simpson' is not one of"):
        csqmi.beam_information([1.0], [0.5], 0.03, 4.5, method="simpson")


def test_bad_pose_plan_and_explore_arguments(m):
    with pytest.raises(ValueError, match=r"pose: expected \(x, y, z, yaw\)"):
        csqmi.pose_information(m, (0, 0, 0))
    with pytest.raises(ValueError, match="pose: must be finite"):
        csqmi.pose_information(m, (0, 0, np.nan, 0))
    with pytest.raises(ValueError, match="laser3d"):
        csqmi.pose_information(m, (0, 0, 0, 0), sensor="laser3d")
    with pytest.raises(ValueError, match="gamma"):
        csqmi.pose_information(m, (0, 0, 0, 0), gamma=-1)
    with pytest.raises(ValueError, match="is outside the map"):
        csqmi.plan(m, (500.0, 0, 0, 0))
    with pytest.raises(ValueError, match="robot.body.radius_m: expected a number"):
        csqmi.plan(m, (0, 0, 0, 0), config={"robot": {"body": {"radius_m": "big"}}})
    with pytest.raises(ValueError, match="robot.bdy: unknown key"):
        csqmi.plan(m, (0, 0, 0, 0), config={"robot": {"bdy": {}}})
    with pytest.raises(ValueError, match="boat"):
        csqmi.plan(m, (0, 0, 0, 0), robot="boat")
    with pytest.raises(ValueError, match="config: expected a dict"):
        csqmi.plan(m, (0, 0, 0, 0), config=[1, 2])
    with pytest.raises(ValueError, match="seed: must not be negative"):
        csqmi.plan(m, (0, 0, 0, 0), seed=-1)
    w = str(FR078)
    with pytest.raises(ValueError, match="max_time_s"):
        csqmi.explore(w, start=(-8.425, 3.275, 0.5, 0.0), max_time_s=-5)
    with pytest.raises(ValueError, match="camera.width_px: expected a non-negative integer"):
        csqmi.explore(w, start=(-8.425, 3.275, 0.5, 0.0), config={"camera": {"width_px": 1.5}})
    with pytest.raises(ValueError, match="loop.max_tme_s: unknown key"):
        csqmi.explore(w, start=(-8.425, 3.275, 0.5, 0.0), config={"loop": {"max_tme_s": 1}})
    with pytest.raises(ValueError, match="is outside the world"):
        csqmi.explore(w, start=(900.0, 0.0, 0.5, 0.0))
    with pytest.raises(ValueError, match=r"start: expected \(x, y, z, yaw\)"):
        csqmi.explore(w, start=(1.0, 2.0))


@pytest.mark.parametrize("name, words", [
    ("plan", ["pose", "metres", "radians", "robot", "policy", "config", "seed"]),
    ("explore", ["start", "metres", "radians", "max_time_s", "seconds", "seed", "config"]),
    ("beam_information", ["ranges", "metres", "sigma_m", "z_max_m", "z_min_m", "nats"]),
    ("map_sequence", ["resolution_m", "max_range_m", "metres", "discretize"]),
])
def test_docstrings_explain_arguments_and_units(name, words):
    doc = getattr(csqmi, name).__doc__
    for w in words:
        assert w in doc, (name, w)


def test_wrong_argument_types_are_type_errors(m):
    with pytest.raises(TypeError, match="world: expected a path"):
        csqmi.explore(42, start=(0, 0, 0.5, 0))
    with pytest.raises(TypeError, match="robot: expected a str"):
        csqmi.plan(m, (0, 0, 0, 0), robot=1)
    with pytest.raises(TypeError, match="seed: expected an int"):
        csqmi.plan(m, (0, 0, 0, 0), seed=1.5)
    with pytest.raises(TypeError, match="max_time_s: expected a number"):
        csqmi.explore(str(FR078), start=(-8.425, 3.275, 0.5, 0.0), max_time_s="long")
