"""bench/bench_search.py: both orders of one world's plan, timed, and the summary over worlds."""

import sys
from pathlib import Path

import pytest
import yaml

from erazem_ros.params import load_config
from movement.exploration import ExplorationConfig
from support import REPO_ROOT

sys.path.insert(0, str(REPO_ROOT / "bench"))
import bench_search as bench  # noqa: E402


def test_one_world_looks_at_its_faces_sooner_in_the_order_that_finds_soonest(tmp_path: Path):
    """gen_5100 (a development seed of the order): same goals, faces looked at after 142 s on
    average in the shortest tour and 101 s in the search order, for a tour 5 % longer."""
    config = load_config(ExplorationConfig, yaml.safe_load(bench.EXPLORATION_CONFIG.read_text()))
    figures = bench.world_figures(5100, tmp_path, config)
    length, finding = figures["length"], figures["finding"]
    assert length["goals"] == finding["goals"] >= 8
    faces = {label: bench.mean_or_none(figures[label]["looked_at_s"]["faces"]) for label in bench.ORDERS}
    assert faces["finding"] < 0.85 * faces["length"], faces
    assert length["tour_s"] <= finding["tour_s"] < 1.3 * length["tour_s"]
    for label in bench.ORDERS:
        looked = figures[label]["looked_at_s"]
        assert len(looked["faces"]) == 8 and all(
            t is None or 0.0 < t <= figures[label]["tour_s"] for t in looked["faces"]
        )


def test_the_summary_means_every_object_and_counts_those_never_looked_at():
    def world(length_faces, finding_faces, tours):
        return {
            label: {
                "looked_at_s": {"faces": faces, "rings": [10.0], "wells": [None]},
                "tour_s": tour,
                "plan_s": 1.0,
            }
            for label, faces, tour in zip(bench.ORDERS, (length_faces, finding_faces), tours)
        }

    worlds = {
        "gen_1": world([100.0, None], [50.0, None], (200.0, 220.0)),
        "gen_2": world([40.0], [40.0], (100.0, 100.0)),
    }
    summary = bench.summary(worlds)
    assert summary["length"]["faces"] == {"mean_s": 70.0, "never": 1, "objects": 3}
    assert summary["finding"]["faces"]["mean_s"] == 45.0
    assert summary["finding"]["wells"] == {"mean_s": None, "never": 2, "objects": 2}
    ratios = summary["median_ratio_finding_to_length"]
    assert ratios["faces"] == pytest.approx(0.75) and ratios["tour"] == pytest.approx(1.05)
