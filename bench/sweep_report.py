"""The sweep's report: a Markdown page and its PNGs from the sweep's results JSON (bench/sweep.py).

Success table (all, per world kind, per fault, per camera), mission-time histogram, time per brain
state, success per generator feature (so a weakness shows by name), and every failure with its
reason and the run's top-down plot.

    python3 bench/sweep_report.py bench/results/sweep.json     # rewrite the report of a sweep
"""

from __future__ import annotations

import json
import statistics
import sys
from collections.abc import Callable
from pathlib import Path

from sweep_mission import borne_out

QUESTIONS = ("asked", "reasked", "manual")  # run_final_task's question counts, in that order


def question_totals(rows: list[dict]) -> dict[str, int]:
    """The missions' questions asked, re-asked and sent to the operator, summed."""
    return {k: sum((r.get("questions") or {}).get(k, 0) for r in rows) for k in QUESTIONS}


def misheard_missions(rows: list[dict]) -> int:
    """How many missions acted on an answer nobody gave (sweep_mission's `misheard`)."""
    return sum(bool(r.get("misheard")) for r in rows)


def _share(rows: list[dict]) -> str:
    done = sum(borne_out(r) for r in rows)
    return f"{done}/{len(rows)} ({100.0 * done / len(rows):.0f} %)" if rows else "-"


def _grouped(rows: list[dict], by: Callable[[dict], list[str]]) -> dict[str, list[dict]]:
    groups: dict[str, list[dict]] = {}
    for row in rows:
        for name in by(row):
            groups.setdefault(name, []).append(row)
    return dict(sorted(groups.items()))


def _percentile(values: list[float], share: float) -> float | None:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(share * len(ordered)))] if ordered else None


def _plots(rows: list[dict], folder: Path) -> dict[str, str]:
    """The histogram of mission times and the time per brain state; name -> PNG path."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    folder.mkdir(parents=True, exist_ok=True)
    made = {}
    done = [r["sim_s"] for r in rows if borne_out(r)]
    failed = [r.get("sim_s") or 0.0 for r in rows if not borne_out(r)]
    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.hist(
        [done, failed],
        bins=20,
        stacked=True,
        label=["DONE (borne out)", "failed"],
        color=["tab:green", "tab:red"],
    )
    ax.set_xlabel("mission sim time (s)")
    ax.set_ylabel("missions")
    ax.legend()
    fig.savefig(folder / "mission_times.png", dpi=100, bbox_inches="tight")
    plt.close(fig)
    made["mission_times"] = folder / "mission_times.png"
    spent: dict[str, list[float]] = {}
    for row in rows:
        for state, seconds in (row.get("time_per_state_s") or {}).items():
            spent.setdefault(state, []).append(seconds)
    if spent:
        states = sorted(spent, key=lambda s: -statistics.mean(spent[s]))
        fig, ax = plt.subplots(figsize=(7, 0.35 * len(states) + 1))
        ax.barh(states, [statistics.mean(spent[s]) for s in states], color="tab:blue")
        ax.invert_yaxis()
        ax.set_xlabel("mean sim s per mission (over the missions that entered the state)")
        fig.savefig(folder / "time_per_state.png", dpi=100, bbox_inches="tight")
        plt.close(fig)
        made["time_per_state"] = folder / "time_per_state.png"
    return made


def write_report(table: dict, report: Path, png_folder: Path) -> None:
    """Write `report` (Markdown) and its PNGs into `png_folder` from a sweep's results `table`."""
    rows = table.get("missions", [])
    plots = _plots(rows, png_folder) if rows else {}
    done_times = [r["sim_s"] for r in rows if borne_out(r)]
    lines = [
        "# Mission sweep",
        "",
        f"Commit {table.get('commit')}, {table.get('machine')}; {len(rows)} of {table.get('grid_size')} missions"
        f" run{'' if table.get('complete') else ' (incomplete)'}. Generated seeds:"
        f" {table.get('generated_seeds') or 'none'}; faults {table.get('faults')}; simulator seeds"
        f" {table.get('seeds')}; camera {table.get('camera')}; time limit {table.get('time_limit_s')} sim s.",
        "Success means the brain ended DONE and the simulator's events bear it out.",
        "",
        "## Success",
        "",
        "| missions | success | median sim s (DONE) | p95 sim s (DONE) | collisions | false trusted objects"
        " | missions acting on a misheard answer | questions asked / re-asked / to the operator |",
        "|---|---|---|---|---|---|---|---|",
        f"| {len(rows)} | {_share(rows)} | {statistics.median(done_times) if done_times else '-'} |"
        f" {_percentile(done_times, 0.95) or '-'} | {sum(r.get('collisions') or 0 for r in rows)} |"
        f" {sum(len(r.get('false_trusted') or []) for r in rows)} | {misheard_missions(rows)} |"
        f" {' / '.join(str(n) for n in question_totals(rows).values())} |",
        "",
        "| group | success | median sim s (DONE) | localiser mean / max (m, median over missions) |",
        "|---|---|---|---|",
    ]
    groupings = {
        "world": lambda r: [r["key"].split("__")[0]],
        "kind": lambda r: ["generated" if r.get("world", "").startswith("gen:") else "given"],
        "fault": lambda r: [r.get("fault", "?")],
        "camera": lambda r: [r.get("camera", "?")],
        "run": lambda r: ["re-run" if r.get("earlier_runs") else "first"],
    }
    for label, by in groupings.items():
        groups = _grouped(rows, by)
        if label == "world" and len(groups) > 12:
            continue  # fifty one-row groups say nothing the failure list does not
        for name, members in groups.items():
            times = [r["sim_s"] for r in members if borne_out(r)]
            errors = [
                r["localisation_error_m"]
                for r in members
                if r.get("localisation_error_m", {}) and r["localisation_error_m"].get("mean") is not None
            ]
            loc = (
                f"{statistics.median(e['mean'] for e in errors):.3f} / {statistics.median(e['max'] for e in errors):.3f}"
                if errors
                else "-"
            )
            lines.append(
                f"| {label} {name} | {_share(members)} | {statistics.median(times) if times else '-'} | {loc} |"
            )
    features = _grouped(rows, lambda r: r.get("world_features") or [])
    lines += ["", "## Success per generator feature", ""]
    if features:
        lines += ["| feature | worlds with it | success |", "|---|---|---|"]
        lines += [f"| {name} | {len(members)} | {_share(members)} |" for name, members in features.items()]
    else:
        lines.append("No generated world with features in this sweep.")
    lines += ["", "## Mission times and time per state", ""]
    lines += [f"![{name}]({path.relative_to(report.parent)})" for name, path in plots.items()]
    reruns = [r for r in rows if r.get("earlier_runs")]
    lines += ["", f"## Re-runs ({len(reruns)})", ""]
    lines += (
        [
            "Missions run again after a fix, the newest run counting above (bench/sweep_merge.py); what"
            " came before, oldest first:",
            "",
        ]
        if reruns
        else ["Every mission above is its world's first run."]
    )
    for row in reruns:
        before = "; ".join(
            f"{run.get('commit')} {run.get('result')} at {run.get('sim_s', '-')} s"
            for run in row["earlier_runs"]
        )
        lines.append(
            f"- **{row['key']}**: {row.get('commit')} {row['result']} at {row.get('sim_s', '-')} s; before: {before}"
        )
    misheard = [r for r in rows if r.get("misheard")]
    lines += ["", f"## Missions that acted on a misheard answer ({len(misheard)})", ""]
    lines += [f"- **{r['key']}**: {'; '.join(r['misheard'])}." for r in misheard] or ["None."]
    failures = [r for r in rows if not borne_out(r)]
    lines += ["", f"## Failures ({len(failures)})", ""]
    for row in failures:
        verdict = f" The simulator: {row['simulator']}." if row.get("simulator") else ""
        lines.append(
            f"- **{row['key']}**: {row['result']} in {row.get('last_state') or '-'} at {row.get('sim_s', '-')} sim s:"
            f" {row.get('reason')}.{verdict} Features: {', '.join(row.get('world_features') or []) or '-'}."
            f" Run folder `{row.get('run_folder')}`."
        )
        if row.get("topdown_copy"):
            lines.append(f"  ![{row['key']}]({row['topdown_copy']})")
    report.parent.mkdir(parents=True, exist_ok=True)
    report.write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    results = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).parent / "results" / "sweep.json"
    out = results.with_suffix(".md")
    write_report(json.loads(results.read_text()), out, out.parent / out.stem)
    print(f"wrote {out}")
