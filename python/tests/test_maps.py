"""Maps from numpy against the C++ side: map_sequence against `csqmi map` (same known cells both
ways, equal probabilities), integrate against a hand-worked ray, queries, files, zero copy."""
import tracemalloc

import numpy as np
import pytest

import csqmi
from conftest import SEQUENCE, run_cli


def known_centers(m):
    return np.vstack([m.free_centers(), m.occupied_centers()])


@pytest.mark.parametrize("resolution, discretize", [(0.1, False), (0.05, True)])
def test_map_sequence_equals_csqmi_map(tmp_path, resolution, discretize):
    out = tmp_path / "cli.csqmi"
    args = ["map", "--input", SEQUENCE, "--resolution", resolution, "--output", out]
    if discretize:
        args.append("--discretize")
    run_cli(*args)
    cli = csqmi.load_map(str(out))
    py = csqmi.map_sequence(str(SEQUENCE), resolution_m=resolution, discretize=discretize)
    assert py.resolution == cli.resolution == resolution
    assert py.num_known == cli.num_known > 10000
    a, b = known_centers(py), known_centers(cli)
    # The same set of known cells, both ways ...
    assert cli.is_known(a).all()
    assert py.is_known(b).all()
    # ... with equal probabilities (and log-odds) at each, and the same states.
    np.testing.assert_array_equal(py.probability(a), cli.probability(a))
    np.testing.assert_array_equal(py.log_odds(b), cli.log_odds(b))
    np.testing.assert_array_equal(py.occupied_centers(), cli.occupied_centers())
    assert py.entropy_bits() == pytest.approx(cli.entropy_bits(), rel=1e-12)


def test_integrate_one_ray_by_hand():
    # One point 1 m along +x from (0.05, 0.05, 0.05) at 0.1 m: cells x = 0..9 are crossed (misses,
    # p = 0.4), the end cell x = 10 is a hit (p = 0.7); nothing else is known.
    m = csqmi.OccupancyMap(resolution_m=0.1)
    st = m.integrate(np.array([[1.05, 0.05, 0.05]], dtype=np.float32), (0.05, 0.05, 0.05))
    assert st["rays_cast"] == 1 and st["cells_occupied"] == 1 and st["cells_free"] == 10
    assert m.num_known == 11
    xs = np.array([[0.05 + 0.1 * i, 0.05, 0.05] for i in range(12)])
    p = m.probability(xs)
    np.testing.assert_allclose(p[:10], 0.4, atol=1e-6)
    assert p[10] == pytest.approx(0.7, abs=1e-6)
    assert p[11] == 0.5  # unknown
    lo = m.log_odds(xs)
    assert lo[0] == pytest.approx(np.log(0.4 / 0.6), abs=1e-6) and np.isnan(lo[11])
    np.testing.assert_array_equal(m.is_known(xs), [True] * 11 + [False])
    np.testing.assert_allclose(m.occupied_centers(), [[1.05, 0.05, 0.05]])
    assert m.free_centers().shape == (10, 3)
    # Entropy of the known cells: 10 H(0.4) + H(0.7), bits.
    h = lambda q: -(q * np.log2(q) + (1 - q) * np.log2(1 - q))  # noqa: E731
    assert m.entropy_bits() == pytest.approx(10 * h(0.4) + h(0.7), rel=1e-5)
    # Beyond max range: space cleared up to it, no hit.
    m2 = csqmi.OccupancyMap(0.1)
    st = m2.integrate(np.array([[10.05, 0.05, 0.05]]), (0.05, 0.05, 0.05), max_range_m=1.0)
    assert st["truncated_max_range"] == 1 and m2.occupied_centers().shape == (0, 3)
    # A NaN point (a camera's no-return pixel) is dropped and counted.
    st = m2.integrate(np.array([[np.nan, 0, 0], [0.55, 0.05, 0.05]]), (0.05, 0.05, 0.05))
    assert st["dropped_nonfinite"] == 1 and st["rays_cast"] == 1


def test_save_load_and_export(tmp_path):
    m = csqmi.map_sequence(str(SEQUENCE))
    m.save(str(tmp_path / "m.csqmi"))
    back = csqmi.load_map(str(tmp_path / "m.csqmi"))
    c = known_centers(m)
    np.testing.assert_array_equal(back.log_odds(c), m.log_odds(c))
    m.export_bt(str(tmp_path / "m.bt"))
    bt = csqmi.load_map(str(tmp_path / "m.bt"))
    # The .bt keeps every known cell and its state (io::exportBt's contract).
    assert bt.num_known == m.num_known
    np.testing.assert_array_equal(bt.occupied_centers(), m.occupied_centers())


def test_queries_read_float64_in_place_and_integrate_float32_in_place():
    m = csqmi.map_sequence(str(SEQUENCE))
    n = 1_000_000
    pts64 = np.zeros((n, 3))
    pts32 = np.zeros((n, 3), dtype=np.float32)

    def peak(f):
        tracemalloc.start()
        f()
        _, top = tracemalloc.get_traced_memory()
        tracemalloc.stop()
        return top

    out = 8 * n  # the (N,) float64 result
    assert peak(lambda: m.probability(pts64)) < out + 1_000_000
    # The oracle of the measurement: float32 points must be converted (24 MB more).
    assert peak(lambda: m.probability(pts32)) > out + 20_000_000
    e = csqmi.OccupancyMap(0.1)
    assert peak(lambda: e.integrate(pts32, (0.0, 0.0, 0.0))) < 1_000_000
    assert peak(lambda: e.integrate(pts64, (0.0, 0.0, 0.0))) > 10_000_000
