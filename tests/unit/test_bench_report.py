"""bench/report.py: the README's results table and docs/results.md are what the results files give."""

from __future__ import annotations

import sys

import pytest

from support import REPO_ROOT

sys.path.insert(0, str(REPO_ROOT / "bench"))
import report  # noqa: E402  (bench/ is a folder of scripts, not a package)


def test_the_readme_table_and_the_results_page_are_current():
    """A figure typed by hand, or a bench rerun without `make report`, fails here."""
    assert report.main(["--check"]) == 0, "run `make report` and commit README.md and docs/results.md"


def test_every_row_names_its_bench_command_and_its_results_file():
    rows = report.all_rows()
    assert len(rows) >= 15
    for row in rows:
        assert "bench/" in row.command and row.command.startswith("`python3 "), row
        assert ".json`" in row.source, row
        assert row.value and "None" not in row.value, row


def test_world_lists_are_short():
    assert report.worlds_text(["default", "gen_1", "gen_2", "gen_3"]) == "default, gen_1–gen_3"
    assert report.worlds_text(["gen_2", "default", "gen_9"]) == "default, gen_2, gen_9"


def test_a_readme_without_the_markers_is_refused():
    with pytest.raises(ValueError, match="markers"):
        report.with_table("# no table here\n", report.all_rows())


def test_the_arm_row_counts_the_attempts_measured_again_by_sight_when_the_rows_say():
    def kind(task: str, place: str, n: int, by_sight: list[int] | None) -> dict:
        row = {"task": task, "place": place, "n": n, "success": 1.0, "within_two": 1.0}
        row.update(s_per_attempt=10.0, misses=0, collisions=0)
        return row | ({"by_sight": by_sight} if by_sight else {})

    bench = {"complete": False, "seeds": [6000, 6003], "commit": "abc1234"}
    bench["summary"] = [kind("pick", "all", 3, [1, 4]), kind("pick", "corner", 3, [1, 4])]
    bench["summary"] += [kind("toss", "all", 2, [2, 2]), kind("toss", "open", 2, [2, 2])]
    row = report.manipulation_row(bench, "", "manipulation.json")
    assert row.value.endswith("tosses 2 of 2, picks 1 of 4") and "by sight" in row.figure
    older = {**bench, "summary": [kind("pick", "all", 3, None), kind("pick", "corner", 3, None)]}
    assert "by sight" not in report.manipulation_row(older, "", "manipulation.json").figure


def test_world_specs_write_runs_of_generated_seeds_as_sweep_py_takes_them():
    worlds = ["default", "gen:1076", "gen:1077", "gen:1078", "gen:1080", "tests/worlds/x.yaml", "gen:5"]
    assert report.world_specs(worlds) == "default gen:1076-1078 gen:1080 tests/worlds/x.yaml gen:5"
    assert report.world_specs([]) == ""
