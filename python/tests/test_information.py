"""beam_information and pose_information against `csqmi info beam` / `csqmi info pose`."""
import json

import numpy as np
import pytest

import csqmi
from conftest import SEQUENCE, run_cli


def random_beam(rng, n):
    ranges = np.cumsum(rng.uniform(0.02, 0.12, n)) + 0.3
    occ = rng.uniform(0.0, 1.0, n)
    occ[rng.uniform(size=n) < 0.3] = 0.5
    return ranges, occ


@pytest.mark.parametrize("method", ["exact", "banded", "mi", "mi-banded", "fsmi"])
def test_beam_information_equals_csqmi_info_beam(tmp_path, method):
    rng = np.random.default_rng(17)
    for trial in range(3):
        ranges, occ = random_beam(rng, 40)
        cells = tmp_path / f"cells{trial}.txt"
        # %.17g: the CLI parses exactly the doubles given to Python.
        cells.write_text("".join(f"{d:.17g} {o:.17g}\n" for d, o in zip(ranges, occ)))
        sigma, z_max, z_min = 0.03, 4.5, 0.2 * trial
        out = run_cli("info", "beam", "--cells", cells, "--sigma", sigma, "--z-max", z_max,
                      "--z-min", z_min, "--method", method, "--json").stdout
        want = json.loads(out)["nats"]
        got = csqmi.beam_information(ranges, occ, sigma_m=sigma, z_max_m=z_max, z_min_m=z_min,
                                     method=method)
        assert got == want  # the same library call on the same doubles


def test_beam_information_hand_worked():
    # One fair cell at 1 m, z_max 5 m, sigma 1 cm: the two events do not overlap, so CSQMI is
    # log 2 (a fair coin observed exactly); see tests/cli/test_cli.sh.
    assert csqmi.beam_information([1.0], [0.5], 0.01, 5.0, method="exact") == pytest.approx(
        np.log(2.0), abs=1e-9)


def test_pose_information_equals_csqmi_info_pose(tmp_path):
    m = csqmi.map_sequence(str(SEQUENCE))
    path = tmp_path / "m.csqmi"
    m.save(str(path))
    # Sensor poses inside the mapped room (the sequence's first camera is near the origin).
    centers = m.free_centers()
    rng = np.random.default_rng(3)
    for i in rng.choice(len(centers), 3, replace=False):
        x, y, z = centers[i]
        for sensor in ("rgbd", "laser2d_omni"):
            want = json.loads(run_cli("info", "pose", "--map", path, "--pose", x, y, z, 0.7,
                                      "--sensor", sensor, "--gamma", 0.3, "--json").stdout)
            got = csqmi.pose_information(m, (x, y, z, 0.7), sensor=sensor, gamma=0.3)
            assert got["csqmi_nats"] == want["csqmi_nats"]
            assert got["independent_sum_nats"] == want["independent_sum_nats"]
            assert got["beams_used"] == want["beams_used"]
            assert got["beams_total"] == want["beams_total"]
