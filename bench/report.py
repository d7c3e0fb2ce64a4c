"""The README's results table and docs/results.md, written from bench/results/*.json (`make report`).

Every figure in those two places comes from a results file that a bench wrote;
nothing is typed by hand. Each row names the bench command and the worlds and
seeds it ran. A results file that is missing leaves its rows out (and says so
on stdout). `--check` writes nothing and fails when either file is not what
the results give, so a figure edited by hand, or a bench rerun without
`make report`, is caught.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "bench" / "results"
README = ROOT / "README.md"
RESULTS_PAGE = ROOT / "docs" / "results.md"
BEGIN = "<!-- results table: written by bench/report.py from bench/results/*.json; edit those, not this -->"
END = "<!-- end of results table -->"


@dataclass(frozen=True)
class Row:
    """One measured figure: what it is, its value, and where it came from."""

    part: str
    figure: str
    value: str
    command: str
    source: str  # worlds / seeds and the results file


def load(name: str) -> dict | None:
    path = RESULTS / name
    return json.loads(path.read_text(encoding="utf-8")) if path.is_file() else None


def cm(metres: float) -> str:
    return f"{100.0 * metres:.1f}"


def span(values: list[float], digits: int = 0, unit: str = "") -> str:
    """'a–b unit' (or 'a unit' when they are equal)."""
    low, high = min(values), max(values)
    text = (
        f"{low:.{digits}f}"
        if round(low, digits) == round(high, digits)
        else f"{low:.{digits}f}–{high:.{digits}f}"
    )
    return f"{text} {unit}".rstrip()


def worlds_text(names: list[str]) -> str:
    """'default, gen_1–gen_7, gen_9' style list of world names (runs of three or more seeds joined)."""
    generated = sorted({int(n[4:]) for n in names if n.startswith("gen_") and n[4:].isdigit()})
    parts = list(dict.fromkeys(n for n in names if not (n.startswith("gen_") and n[4:].isdigit())))
    runs: list[list[int]] = []
    for seed in generated:
        if runs and seed == runs[-1][-1] + 1:
            runs[-1].append(seed)
        else:
            runs.append([seed])
    for run in runs:
        parts += [f"gen_{run[0]}–gen_{run[-1]}"] if len(run) > 2 else [f"gen_{seed}" for seed in run]
    return ", ".join(parts)


# --- one function per results file: the rows it gives -------------------------------------


def simulator_rows() -> list[Row]:
    sim = load("sim.json")
    if not sim:
        return []
    full, small = sim["results"]["640x480"], sim["results"]["320x240"]
    return [
        Row(
            "simulator",
            "real-time factor, every sensor, Kinect 640 × 480 at 10 Hz (320 × 240)",
            f"{full['real_time_factor']:.2f} ({small['real_time_factor']:.2f}); render "
            f"{full['render']['median_ms']:.1f} ms a frame",
            "`python3 bench/bench_sim.py`",
            f"{sim['world']} world, bridge alone; `sim.json`",
        )
    ]


def system_rows() -> list[Row]:
    rows = []
    paced, unpaced, mission = load("system.json"), load("system_unpaced.json"), load("system_mission.json")
    if paced:
        fast = f", {unpaced['real_time_factor']:.3f} as fast as it can" if unpaced else ""
        rows.append(
            Row(
                "whole robot",
                "real-time factor with every node, Kinect 640 × 480, real time asked",
                f"{paced['real_time_factor']:.3f}{fast}; {paced['cpu_total_per_sim_s']:.2f} CPU s per sim s",
                "`python3 bench/bench_system.py` (`--real-time-factor 0`)",
                f"default world, {paced['drive']['goals']} fixed goals; `system.json`, `system_unpaced.json`",
            )
        )
    if mission:
        rows.append(
            Row(
                "whole robot",
                "whole mission at 640 × 480, real time asked",
                f"{mission['drive']['result']} at {mission['drive']['sim_s']:.0f} sim s, real-time factor "
                f"{mission['real_time_factor']:.3f}",
                "`python3 bench/bench_system.py --mission`",
                "default world; `system_mission.json`",
            )
        )
    return rows


def navigation_rows() -> list[Row]:
    rows = []
    worlds = load("navigation_worlds.json")
    if worlds:
        drives = {w["world"]: w["drive"] for w in worlds["worlds"] if "drive" in w}
        default = drives["default"]
        kinds: dict[str, list[dict]] = {}
        for w in worlds["worlds"]:
            if "drive" in w and w["world"] != "default":
                kinds.setdefault(w.get("kind", "generated"), []).append(w["drive"])
        per_kind = "; ".join(
            f"{kind} worlds mean {span([100 * d['loc_error_mean_m'] for d in ds], 1)}, p95 "
            f"{span([100 * d['loc_error_p95_m'] for d in ds], 1)}"
            for kind, ds in kinds.items()
        )
        rows.append(
            Row(
                "localiser",
                "error while driving, mean / p95 / max (cm)",
                f"default {cm(default['loc_error_mean_m'])} / {cm(default['loc_error_p95_m'])} / "
                f"{cm(default['loc_error_max_m'])}; {per_kind}; max of all "
                f"{cm(max(d['loc_error_max_m'] for d in drives.values()))}",
                f"`python3 bench/bench_navigation.py {worlds.get('arguments', '--generated 10 --thin 5')}`",
                f"{worlds_text(list(drives))}, {worlds['goals_per_world']} goals each; `navigation_worlds.json`",
            )
        )
        rows.append(
            Row(
                "planner",
                "goals reached, collisions",
                f"{sum(d['reached'] for d in drives.values())} of {sum(d['goals'] for d in drives.values())}, "
                f"{sum(d['collisions'] for d in drives.values())} collisions",
                f"`python3 bench/bench_navigation.py {worlds.get('arguments', '--generated 10 --thin 5')}`",
                f"{worlds_text(list(drives))}; `navigation_worlds.json`",
            )
        )
    timing = load("navigation.json")
    if timing:
        small, large, updates = (
            timing["planning_default_map"],
            timing["planning_20x20_map"],
            timing["localiser_updates"],
        )
        rows.append(
            Row(
                "planner",
                "global plan, mean / max (ms)",
                f"{small['map_cells']} map {small['mean_ms']:.1f} / {small['max_ms']:.1f}; "
                f"{large['map_cells']} map {large['mean_ms']:.0f} / {large['max_ms']:.0f}",
                "`python3 bench/bench_navigation.py`",
                f"default map and a 20 × 20 m map, {small['plans']} and {large['plans']} plans; `navigation.json`",
            )
        )
        rows.append(
            Row(
                "localiser",
                "update time per scan, mean / p95 (ms); particles",
                f"{updates['update_mean_ms']:.1f} / {updates['update_p95_ms']:.1f}; "
                f"{updates['particles_min']}–{updates['particles_max']} (mean {updates['particles_mean']:.0f})",
                "`python3 bench/bench_navigation.py`",
                f"default world, {timing['drive']['goals']}-goal drive; `navigation.json`",
            )
        )
    study = load("localiser_study.json")
    if study:
        fine = [w for w in study["worlds"] if w["world"] != "default"]
        rows.append(
            Row(
                "localiser",
                "replayed drives, mean error on the 5 cm / 2.5 cm / 1 cm map (cm)",
                f"{span([100 * w['replays']['0.05']['mean_m'] for w in fine], 1)} / "
                f"{span([100 * w['replays']['0.025']['mean_m'] for w in fine], 1)} / "
                f"{span([100 * w['replays']['0.01']['mean_m'] for w in fine], 1)}; the scan fits the true "
                f"walls to {span([1000 * w['scan']['residual_at_stamp_m'] for w in study['worlds']], 1)} mm",
                "`python3 bench/bench_localiser.py --record-traits DIR`",
                f"{len(fine)} thin-walled development worlds, one per trait (docs/navigation.md);"
                " `localiser_study.json`",
            )
        )
    wells = load("navigation_wells.json")
    if wells:
        rows.append(
            Row(
                "planner",
                "drives grazing wells (0.2 m beside each): goals reached, collisions",
                f"{sum(w['reached'] for w in wells['worlds'])} of {sum(w['goals'] for w in wells['worlds'])}, "
                f"{sum(w['collisions'] for w in wells['worlds'])} collisions",
                "`python3 bench/bench_navigation.py --wells`",
                f"{worlds_text([w['world'] for w in wells['worlds']])}; `navigation_wells.json`",
            )
        )
    return rows


def perception_rows() -> list[Row]:
    rows = []
    faces = load("faces.json")
    if faces:
        loc = faces["localisation_error_m"]
        pipe = faces["pipeline_640x480"]
        rows.append(
            Row(
                "faces",
                "single-detection error median / p90 / max (cm); pipeline per 640 × 480 frame",
                f"{cm(loc['median'])} / {cm(loc['p90'])} / {cm(loc['max'])}; {pipe['median_ms']:.0f} ms",
                "`python3 bench/bench_faces.py`",
                f"{faces['world']} world; `faces.json`",
            )
        )
    recognition = load("faces_recognition.json")
    if recognition:
        right, strangers = [], []
        for world in recognition["worlds"].values():
            chosen = recognition_choice(world)
            right.append(chosen["per_detection"])
            strangers.append(chosen["stranger_rejection"])
        rows.append(
            Row(
                "faces",
                "recognition per detection; strangers rejected (held-out renders)",
                f"{span(right, 3)}; {span(strangers, 2)}",
                "`python3 bench/bench_faces.py --part recognition`",
                f"{worlds_text(list(recognition['worlds']))}; `faces_recognition.json`",
            )
        )
    objects = load("objects.json")
    if objects:
        for kind, label in (("ring", "rings"), ("cylinder", "wells")):
            error, ms = objects[kind]["position_error_m"], objects["time_ms"][kind]
            rows.append(
                Row(
                    label,
                    "single-detection error median / p90 / max (cm); detector per frame; false detections",
                    f"{cm(error['median'])} / {cm(error['p90'])} / {cm(error['max'])}; {ms['median']:.1f} ms; "
                    f"{objects[kind]['false_detections']}",
                    "`python3 bench/bench_objects.py`",
                    f"default world, {objects['frames']} frames; `objects.json`",
                )
            )
    false_wells = load("false_wells.json")
    if false_wells:
        shipped = false_wells.get("shipped", false_wells)  # the detector as it ships (with its shape check)
        total = shipped["total"]
        without = false_wells.get("without_shape_check", {}).get("total")
        rows.append(
            Row(
                "wells",
                "false wells at obstacle cubes; wells detected, of views of them",
                f"{total['false_wells']} in {total['cube_views']} views of cubes; "
                f"{total['well_detection_rate']:.3f} of {total['well_views']} views of wells"
                + (f" (without the shape check: {without['false_wells']} false)" if without else ""),
                "`python3 bench/bench_false_wells.py`",
                f"{worlds_text([w['world'] for w in shipped['worlds']])} (never tuned on), the true pose and four"
                " poses off by the localiser's error; `false_wells.json`",
            )
        )
    false_rings = load("false_rings.json")
    if false_rings:
        total = false_rings["total"]
        source = (
            f"{worlds_text([w['world'] for w in false_rings['worlds']])} (never tuned on), the true pose;"
            " `false_rings.json`"
        )
        rows.append(
            Row(
                "rings",
                "false rings at wall ends, cubes and rings; rings detected, of views of them",
                f"{total['shipped_false']} in {total['views']} views; {total['shipped_detection_rate']:.3f} of"
                f" {total['ring_views']} views of rings (without the tube test:"
                f" {total['without_tube_coverage_false']} false, {total['without_tube_coverage_detection_rate']:.3f})",
                "`python3 bench/bench_false_rings.py`",
                source,
            )
        )
        if "faces_shipped_false" in total:
            rows.append(
                Row(
                    "faces",
                    "false faces at wall ends, cubes and rings (no person within 0.5 m); true detections",
                    f"{total['faces_shipped_false']} in {total['views']} views, {total['faces_shipped_true']} true"
                    f" detections (without the height band: {total['faces_without_height_band_false']} false,"
                    f" {total['faces_without_height_band_true']} true)",
                    "`python3 bench/bench_false_rings.py`",
                    source,
                )
            )
    colours = load("colours.json")
    if colours:
        chosen = colours["chosen"]
        row = next(
            r for r in colours["rows"] if r["method"] == chosen["method"] and r["space"] == chosen["space"]
        )
        rows.append(
            Row(
                "colours",
                f"held-out rings / wells, {chosen['method'].replace('_', ' ')} in {chosen['space'].upper()}"
                " (under darker light); tinted by a few RGB units; fresh worlds (darker; tinted)",
                f"{row['rings']:.3f} / {row['cylinders']:.3f} ({row['dim rings']:.3f} / {row['dim cylinders']:.3f});"
                f" {row.get('tinted', float('nan')):.3f}; {row.get('fresh', float('nan')):.3f}"
                f" ({row.get('fresh dim', float('nan')):.3f}; {row.get('fresh tinted', float('nan')):.3f})",
                "`python3 bench/bench_colours.py`",
                f"generated worlds 21–23 (held out), {worlds_text([f'gen_{s}' for s in colours.get('fresh_seeds', [])])} (fresh);"
                " `colours.json`",
            )
        )
    detect = load("detectability.json")
    if detect:
        rows.append(
            Row(
                "detectability",
                f"where one frame detects it in >= {detect['envelope_rate']:.0%} of views: range from the robot"
                " (m), most degrees off the normal",
                "; ".join(
                    f"{kind}s {part['envelope']['min_range_m']}–{part['envelope']['max_range_m']}"
                    + (f", {part['envelope']['max_angle_deg']:.0f}°" if kind != "well" else ", all round")
                    for kind, part in detect["kinds"].items()
                ),
                "`python3 bench/bench_detectability.py`",
                f"{worlds_text(detect['worlds'])}, {detect['views']} views at {detect['camera']}; `detectability.json`",
            )
        )
    robust = load("robustifier.json")
    if robust:
        live = robust["live"]
        rows.append(
            Row(
                "robustifier",
                "objects found of those present (faces, rings, wells); worst error (cm)",
                ", ".join(f"{live[k]['found']}/{live[k]['present']}" for k in ("face", "ring", "cylinder"))
                + "; "
                + " / ".join(cm(live[k]["error_max_m"]) for k in ("face", "ring", "cylinder"))
                + f"; {sum(len(live[k]['false_positives']) for k in live)} false",
                "`python3 bench/bench_robustifier.py`",
                "default world drive; `robustifier.json`",
            )
        )
    return rows


def recognition_choice(world: dict) -> dict:
    """The candidate the face node runs on that world (`recogniser: auto`), marked "(chosen)"."""
    return next(v for k, v in world["candidates"].items() if k.endswith("(chosen)"))


def movement_rows() -> list[Row]:
    rows = []
    fine = load("movement_fine_approach.json")
    if fine:
        summaries = {name: w["fine_approach"] for name, w in fine["worlds"].items()}
        rows.append(
            Row(
                "movement",
                "fine approach to toss and pick points: reached; end error mean / max (cm)",
                f"{sum(s['reached'] for s in summaries.values())} of {sum(s['tried'] for s in summaries.values())};"
                f" {span([100 * s['error_m_mean'] for s in summaries.values()], 1)} / "
                f"{cm(max(s['error_m_max'] for s in summaries.values()))}",
                f"`python3 bench/bench_movement.py {fine.get('arguments') or '--section fine_approach --generated 5'}`",
                (
                    f"{worlds_text(list(summaries))} (bench_navigation's"
                    f" {' and '.join(sorted(set(fine['kinds'].values()) - {'default'}))} worlds)"
                    if fine.get("kinds")
                    else f"default, generated seeds 1–{len(summaries) - 1}"
                )
                + "; `movement_fine_approach.json`",
            )
        )
    exploration = load("movement_exploration.json")
    if exploration:
        smart = {name: w["smart"]["time_to_95_s"] for name, w in exploration["worlds"].items()}
        base = [w["baseline"]["time_to_95_s"] for w in exploration["worlds"].values()]
        rows.append(
            Row(
                "exploration",
                "time to see 95 % of the walls, smart tour (1 m grid tour)",
                f"{span([t for t in smart.values() if t is not None], 0, 's')} in the"
                f" {sum(t is not None for t in smart.values())} of {len(smart)} worlds it reached 95 %"
                f" (grid reached 95 % in {sum(t is not None for t in base)})",
                "`python3 bench/bench_movement.py --section exploration`",
                f"{worlds_text(list(smart))}; `movement_exploration.json`",
            )
        )
    detection = load("movement_detection.json")
    if detection:
        worlds = detection["worlds"]
        limit = detection["detect_max_incidence_deg"]

        def badly_seen(label: str) -> int:
            views = [v for w in worlds.values() for v in w[label]["best_face_view_deg"].values()]
            return sum(v is None or v > limit for v in views)

        faces = sum(len(w["with"]["best_face_view_deg"]) for w in worlds.values())
        added = [w["with"]["goals"] - w["without"]["goals"] for w in worlds.values()]
        rows.append(
            Row(
                "exploration",
                f"faces no goal views within {limit:.0f} deg of their normal at 0.6–2.5 m, with goals"
                " for detection (without); goals added; walls detected",
                f"{badly_seen('with')} of {faces} ({badly_seen('without')}); {span(added)};"
                f" {span([100 * w['with']['wall_detected'] for w in worlds.values()], 0, '%')}"
                f" ({span([100 * w['without']['wall_detected'] for w in worlds.values()], 0, '%')})",
                "`python3 bench/bench_movement.py --section detection`",
                f"generated seeds {detection['seeds'][0]}–{detection['seeds'][1]}, features drawn;"
                " `movement_detection.json`",
            )
        )
    search = load("search.json")
    if search:
        summary = search["summary"]
        ratios = summary["median_ratio_finding_to_length"]

        def looked(label: str) -> str:
            return " / ".join(f"{summary[label][kind]['mean_s']:.0f}" for kind in ("faces", "rings", "wells"))

        rows.append(
            Row(
                "exploration",
                "search order on paper: mean s until a face / ring / well is looked at, order that finds"
                " soonest (shortest tour); tour s, median",
                f"{looked('finding')} ({looked('length')}); median ratio per world"
                f" {ratios['faces']:.2f} / {ratios['rings']:.2f} / {ratios['wells']:.2f};"
                f" tour {summary['finding']['tour_s_median']:.0f} s ({summary['length']['tour_s_median']:.0f} s)",
                "`python3 bench/bench_search.py`",
                f"generated seeds {search['seeds'][0]}–{search['seeds'][1]}, features drawn; `search.json`",
            )
        )
    for name, label in (
        ("manipulation.json", ""),
        ("manipulation_map_shifted.json", ", maps shifted 5 cm, 1 deg"),
    ):
        bench = load(name)
        if bench and bench["rows"]:
            rows.append(manipulation_row(bench, label, name))
    return rows


def manipulation_row(bench: dict, label: str, name: str) -> Row:
    """bench_manipulation.py's figures: success per task and kind of place, misses, collisions."""
    every = {(t["task"], t["place"]): t for t in bench["summary"]}
    kinds = "; ".join(
        f"{t['task']} {t['place']} {round(t['success'] * t['n'])}/{t['n']}"
        for (task, place), t in sorted(every.items())
        if place != "all"
    )
    whole = [every[(task, "all")] for task in ("toss", "pick") if (task, "all") in every]
    n = sum(t["n"] for t in whole)
    within_two = sum(t["within_two"] * t["n"] for t in whole) / n
    tries = [t["s_per_attempt"] for t in whole if t["s_per_attempt"] is not None]
    done = "" if bench["complete"] else " (incomplete)"
    sight = [
        f"{ {'toss': 'tosses', 'pick': 'picks'}[t['task']] } {t['by_sight'][0]} of {t['by_sight'][1]}"
        for t in whole
        if t.get("by_sight") and t["by_sight"][1]
    ]
    return Row(
        "arm",
        f"tosses and picks at hard placements{label}: within two tries; per kind; misses; collisions;"
        " sim s per try" + ("; arm attempts with the object measured again by sight" if sight else ""),
        f"{within_two:.3f} of {n}{done}; {kinds}; {sum(t['misses'] for t in whole)};"
        f" {sum(t['collisions'] for t in whole)}; {span(tries, 0)}"
        + (f"; {', '.join(sight)}" if sight else ""),
        "`python3 bench/bench_manipulation.py" + (" --map-shifted`" if label else "`"),
        f"generated seeds {bench['seeds'][0]}–{bench['seeds'][-1]}, hard cases forced, at {bench['commit']};"
        f" `{name}`",
    )


def mission_rows() -> list[Row]:
    rows = []
    for name, label, command in (
        (
            "mission.json",
            "missions, text speech",
            "`python3 bench/bench_mission.py --seeds 1 2 3 4 5 6 --no-mumble --camera 320x240`",
        ),
        (
            "mission_audio.json",
            "missions, spoken answers at 20 dB",
            "`python3 bench/bench_mission.py --speech audio --seeds 1 2 3`",
        ),
    ):
        results = load(name)
        if not results:
            continue
        missions = results["missions"]
        done = [m for m in missions if m["result"] == "DONE"]
        worlds = [m["world"] + (" mumbling" if m.get("mumble") else "") for m in missions]
        rows.append(
            Row(
                "mission",
                f"{label}: DONE; sim time of those DONE",
                f"{len(done)} of {len(missions)}; {span([m['sim_s'] for m in done], 0, 's')} "
                f"(median {statistics.median(m['sim_s'] for m in done):.0f} s)",
                command,
                f"{worlds_text(worlds)}, {results['camera']}"
                + (f", at {results['measured_at']}" if results.get("measured_at") else "")
                + f"; `{name}`",
            )
        )
    sweep = load("sweep.json")
    late = load("sweep_depth_late.json")
    fresh = load("sweep_fresh.json")
    for table, name, label, command in (
        (sweep, "sweep.json", "sweep", "`python3 bench/sweep.py`"),
        (
            fresh,
            "sweep_fresh.json",
            "sweep at one commit",
            f"`python3 bench/sweep.py --worlds {world_specs((fresh or {}).get('worlds', []))} --camera 320x240"
            " --out bench/results/sweep_fresh.json`",
        ),
        (
            late,
            "sweep_depth_late.json",
            "sweep, depth stamped 100 ms late",
            f"`python3 bench/sweep.py --faults {' '.join((late or {}).get('faults', []))} --camera 320x240"
            " --out bench/results/sweep_depth_late.json`",
        ),
    ):
        if table and table.get("missions_run"):
            rows.append(
                Row(
                    "mission",
                    f"{label}: success rate; median / p95 sim time of those DONE; failures",
                    sweep_figures(table),
                    command,
                    sweep_source(table, name, faults=table is sweep),
                )
            )
    audio = load("sweep_audio.json")
    if audio and audio.get("missions_run"):
        from sweep_report import misheard_missions, question_totals

        missions = audio["missions"]
        misheard, asked = misheard_missions(missions), question_totals(missions)
        rows.append(
            Row(
                "mission",
                "sweep, spoken answers, 30 % mumbled: success rate; median sim time of those DONE; missions"
                " acting on a misheard answer; questions asked / re-asked / to the operator",
                f"{audio['success_rate']:.3f} of {sweep_count(audio)}; {seconds(audio['sim_s_median_done'])};"
                f" {misheard}; {asked['asked']} / {asked['reasked']} / {asked['manual']}",
                f"`python3 bench/sweep.py --faults {' '.join(audio['faults'])} --out bench/results/sweep_audio.json`",
                sweep_source(audio, "sweep_audio.json"),
            )
        )
    located = [m["localisation_error_m"] for m in (sweep or {}).get("missions", []) if sweep_localised(m)]
    if located:
        rows.append(
            Row(
                "localiser",
                "in the sweep's missions: mean per mission (median); largest error per mission (median) (cm)",
                f"{span([100 * e['mean'] for e in located], 1)} ({100 * statistics.median(e['mean'] for e in located):.1f});"
                f" {span([100 * e['max'] for e in located], 1)} ({100 * statistics.median(e['max'] for e in located):.1f})",
                "`python3 bench/sweep.py`",
                f"{len(located)} missions of the sweep, each /amcl_pose against the truth at its stamp; `sweep.json`",
            )
        )
    oracle = load("oracle.json")
    if oracle and oracle["summary"]["median_ratio"] is not None:
        done = [r for r in oracle["rows"] if r["ratio"] is not None]
        rows.append(
            Row(
                "mission",
                "oracle bound (a robot that knows where everything is: the women nearest first, the"
                " same planner speeds, measured handling): oracle sim s; real / oracle, median;"
                " real / oracle in the fastest order of the women (it knows every answer too), median",
                f"{span([r['oracle_s'] for r in oracle['rows']], 0, 's')};"
                f" {span([r['ratio'] for r in done], 2)} (median {oracle['summary']['median_ratio']:.2f});"
                + (
                    f" {oracle['summary']['median_ratio_fastest']:.2f}"
                    if oracle["summary"].get("median_ratio_fastest")
                    else " not measured"
                ),
                "`python3 bench/bench_oracle.py`",
                f"the sweep's missions DONE ({worlds_text([r['world'].replace('gen:', 'gen_') for r in done])});"
                " `oracle.json`",
            )
        )
    return rows


def world_specs(worlds: list[str]) -> str:
    """`worlds` as sweep.py's --worlds takes them, runs of consecutive generated seeds as gen:A-B."""
    specs: list[str] = []
    run: list[int] = []

    def close() -> None:
        if run:
            specs.append(f"gen:{run[0]}" if len(run) == 1 else f"gen:{run[0]}-{run[-1]}")
            run.clear()

    for world in worlds:
        seed = world[4:] if world.startswith("gen:") else ""
        if seed.isdigit() and (not run or int(seed) == run[-1] + 1):
            run.append(int(seed))
            continue
        close()
        if seed.isdigit():
            run.append(int(seed))
        else:
            specs.append(world)
    close()
    return " ".join(specs)


def sweep_localised(mission: dict) -> bool:
    """Whether a sweep row's localisation figures are measured against the truth at each stamp
    (rows from runs before were measured again from their bags: tools/localisation_from_bag.py)."""
    figures = mission.get("localisation_error_m") or {}
    return figures.get("mean") is not None and "measure" in figures


def sweep_figures(sweep: dict) -> str:
    """A sweep's success rate, median / p95 sim time of its DONE missions and failure count."""
    return (
        f"{sweep['success_rate']:.3f} of {sweep_count(sweep)}; {seconds(sweep['sim_s_median_done'])} / "
        f"{seconds(sweep['sim_s_p95_done'])}; {len(sweep['failures'])}"
    )


def sweep_source(sweep: dict, name: str, faults: bool = False) -> str:
    """A sweep's worlds, simulator seeds, (faults,) camera, commit and file, for its row's last column."""
    listed = f", faults {', '.join(sweep['faults'])}" if faults else ""
    return (
        f"{sweep_worlds(sweep)}, simulator seeds {', '.join(map(str, sweep['seeds']))}{listed}, camera"
        f" {', '.join(sweep.get('camera', []))} at {sweep.get('commit', '')}; `{name}`"
    )


def sweep_worlds(sweep: dict) -> str:
    """The worlds the sweep's missions ran on (not every world planned), 'gen:N' written gen_N."""
    ran = [str(m.get("world", "")).replace("gen:", "gen_") for m in sweep.get("missions", [])]
    return worlds_text(ran or [str(w).replace("gen:", "gen_") for w in sweep["worlds"]])


def sweep_count(sweep: dict) -> str:
    """'N missions', or 'N of M missions (the sweep is still running or was stopped)'."""
    run, grid = sweep["missions_run"], sweep.get("grid_size", sweep["missions_run"])
    return (
        f"{run} missions"
        if sweep.get("complete", True) or run >= grid
        else f"{run} of {grid} missions (incomplete)"
    )


def seconds(value: float | None) -> str:
    return "–" if value is None else f"{value:.0f} s"


def fault_worlds(results: dict) -> dict[str, list[dict]]:
    by_world: dict[str, list[dict]] = {}
    for run in results["runs"]:
        by_world.setdefault(run["world"], []).append(run)
    return by_world


def fault_rows() -> list[Row]:
    results = load("faults.json")
    if not results:
        return []
    by_world = fault_worlds(results)
    parts = []
    for world, runs in by_world.items():
        done = sum(r["state"] == "DONE" for r in runs)
        seeds = sorted({r["seed"] for r in runs})
        seed_text = f"seed {seeds[0]}" if len(seeds) == 1 else f"seeds {seeds[0]}–{seeds[-1]}"
        parts.append(f"{world} {done}/{len(runs)} ({seed_text})")
    everything = results["runs"]
    return [
        Row(
            "faults",
            f"whole missions DONE under each of {len({r['fault'] for r in results['runs']})} faults"
            " (fault-free included)",
            "; ".join(parts) + f"; {sum(len(r.get('crashes', [])) for r in everything)} crashes, "
            f"{sum(r.get('timeouts', 0) for r in everything)} time-outs, "
            f"{sum(r.get('collisions', 0) for r in everything)} collisions",
            "`python3 bench/bench_faults.py --worlds W --runs 5` (gen_4: `--runs 1`)",
            "W: the worlds listed (mission_room is tests/worlds/mission_room.yaml), 320 × 240; `faults.json`",
        )
    ]


def speech_rows() -> list[Row]:
    results = load("speech.json")
    if not results or "rows" not in results or "voice" not in results["rows"][0]:
        return []
    at = {(r["snr_db"], r["voice"], r["wording"]): r for r in results["rows"]}
    rows = []
    for snr in results["snrs_db"]:
        answers, strangers = at[(snr, "all", "sim")], at[(snr, "all", "non_answer")]
        rows.append(
            Row(
                "speech",
                f"answers at {snr:.0f} dB (every voice): right within two tries; ending on a wrong value;"
                " non-answers given a value",
                f"{answers['within_two_tries']:.2f}; {answers['wrong']:.1%}; {strangers['valued']:.1%}",
                f"`python3 bench/bench_speech.py` (seeds {' '.join(map(str, results['seeds']))})",
                f"the simulator's phrasings, {answers['n']} answers, {strangers['n']} non-answers; `speech.json`",
            )
        )
    return rows


SECTIONS: list[Callable[[], list[Row]]] = [
    simulator_rows,
    system_rows,
    navigation_rows,
    perception_rows,
    movement_rows,
    mission_rows,
    fault_rows,
    speech_rows,
]
# the README's short table leaves these to docs/results.md
RESULTS_PAGE_ONLY = {
    ("planner", "drives grazing wells"),
    ("wells", "false wells at obstacle cubes"),
    ("rings", "false rings at wall ends"),
    ("faces", "false faces at wall ends"),
    ("planner", "global plan"),
    ("localiser", "update time"),
    ("robustifier", ""),
    ("exploration", ""),
    ("detectability", ""),
}


def all_rows() -> list[Row]:
    return [row for section in SECTIONS for row in section()]


def table(rows: list[Row]) -> str:
    lines = ["| part | figure | measured | from |", "| --- | --- | --- | --- |"]
    lines += [f"| {r.part} | {r.figure} | {r.value} | {r.command}; {r.source} |" for r in rows]
    return "\n".join(lines)


def readme_rows(rows: list[Row]) -> list[Row]:
    """The README's short table: the figures a newcomer asks for first."""
    return [
        r for r in rows if not any(r.part == part and r.figure.startswith(f) for part, f in RESULTS_PAGE_ONLY)
    ]


def fault_table(results: dict) -> str:
    """Per world and fault: missions DONE, median sim time against the world's fault-free median."""
    lines = [
        "| world | fault | DONE | sim s (median) | × fault-free (median) | measured at |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for world, runs in fault_worlds(results).items():
        clean = [r["sim_s"] for r in runs if r["fault"] == "none" and r["state"] == "DONE"]
        clean_median = statistics.median(clean) if clean else None
        for fault in dict.fromkeys(r["fault"] for r in runs):
            mine = [r for r in runs if r["fault"] == fault]
            done = [r["sim_s"] for r in mine if r["state"] == "DONE"]
            median = statistics.median(done) if done else None
            ratio = f"{median / clean_median:.2f}" if median and clean_median else "–"
            commits = sorted({str(r.get("measured_at")) for r in mine if r.get("measured_at")})
            reruns = sum("replaces" in r for r in mine)
            note = ", ".join(commits) + (f" ({reruns} re-measured after a fix)" if reruns else "")
            lines.append(
                f"| {world} | {fault} | {len(done)}/{len(mine)} | {median:.0f} | {ratio} | {note or '–'} |"
                if median
                else f"| {world} | {fault} | 0/{len(mine)} | – | – | {note or '–'} |"
            )
    return "\n".join(lines)


def node_cpu_table(paced: dict, unpaced: dict | None) -> str:
    lines = ["| node | CPU s per sim s, real time asked | as fast as it can |", "| --- | --- | --- |"]
    for node, figures in paced["nodes"].items():
        other = unpaced["nodes"].get(node, {}).get("cpu_per_sim_s") if unpaced else None
        lines.append(f"| `{node}` | {figures['cpu_per_sim_s']:.3f} | {other if other is not None else '–'} |")
    return "\n".join(lines)


def navigation_table(worlds: dict) -> str:
    lines = [
        "| world | kind | walls (cm) | goals reached | collisions | localiser mean / p95 / max (cm) |"
        " replayed on the 5 cm map, mean / p95 (cm) |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    for w in worlds["worlds"]:
        if "drive" not in w:
            lines.append(f"| {w['world']} | {w.get('kind', '')} | | | | {w.get('error', '')} | |")
            continue
        d, coarse = w["drive"], w["replay"].get("0.05", {})
        replayed = f"{cm(coarse['loc_error_mean_m'])} / {cm(coarse['loc_error_p95_m'])}" if coarse else ""
        lines.append(
            f"| {w['world']} | {w.get('kind', 'generated')} | {cm(w['wall_thickness_min_m'])}–"
            f"{cm(w['wall_thickness_max_m'])} | {d['reached']}/{d['goals']} | {d['collisions']} | "
            f"{cm(d['loc_error_mean_m'])} / {cm(d['loc_error_p95_m'])} / {cm(d['loc_error_max_m'])} | {replayed} |"
        )
    return "\n".join(lines)


def localiser_study_table(study: dict) -> str:
    """Per recorded drive: dead reckoning, the scan's fit to the true walls, and the replays."""
    resolutions = list(study["worlds"][0]["replays"])
    lines = [
        "| world | walls (cm) | odometry alone, mean (cm) | scan vs true walls (mm) | "
        + " | ".join(f"{float(r) * 100:g} cm map, mean / p95 (cm)" for r in resolutions)
        + " |",
        "| --- | --- | --- | --- | " + " | ".join("---" for _ in resolutions) + " |",
    ]
    for w in study["worlds"]:
        cells = " | ".join(
            f"{cm(w['replays'][r]['mean_m'])} / {cm(w['replays'][r]['p95_m'])}" for r in resolutions
        )
        lines.append(
            f"| {w['world']} | {w['walls_cm'][0]:.1f}–{w['walls_cm'][1]:.1f} | {cm(w['odometry']['mean_m'])} | "
            f"{1000 * w['scan']['residual_at_stamp_m']:.1f} | {cells} |"
        )
    return "\n".join(lines)


def mission_table(results: dict) -> str:
    lines = ["| world | result | sim s | wall s | questions | why |", "| --- | --- | --- | --- | --- | --- |"]
    for m in results["missions"]:
        lines.append(
            f"| {m['world']}{' (mumbling)' if m.get('mumble') else ''} | {m['result']} | {m['sim_s']:.0f} | "
            f"{m['wall_s']:.0f} | {m['questions']['asked']} | {m['why']} |"
        )
    return "\n".join(lines)


def recognition_table(results: dict) -> str:
    """Per recogniser and world: right per detection, strangers rejected (* the node's choice), ms a face."""
    chosen = " (chosen)"
    worlds = list(results["worlds"])
    by_name = {
        w: {
            k.removesuffix(chosen): (v, k.endswith(chosen))
            for k, v in results["worlds"][w]["candidates"].items()
        }
        for w in worlds
    }
    candidates = list(dict.fromkeys(c for w in worlds for c in by_name[w]))
    lines = [
        "| recogniser | " + " | ".join(worlds) + " | ms a face |",
        "| --- | " + " | ".join("---" for _ in worlds) + " | --- |",
    ]
    for candidate in candidates:
        cells, ms = [], []
        for world in worlds:
            figures, picked = by_name[world].get(candidate, (None, False))
            if figures is None:
                cells.append("–")
                continue
            mark = " *" if picked else ""
            cells.append(f"{figures['per_detection']:.3f}, {figures['stranger_rejection']:.2f}{mark}")
            ms.append(figures["ms_per_face"])
        lines.append(f"| {candidate} | " + " | ".join(cells) + f" | {span(ms, 0) if ms else '–'} |")
    return "\n".join(lines)


def detectability_table(results: dict) -> str:
    """Per kind and range: detected (named) per angle; faces also the Haar box edge in pixels."""
    lines = []
    for kind, part in results["kinds"].items():
        angles = sorted({r["angle_deg"] for r in part["rows"]})
        head = (
            "| range m | " + " | ".join(f"{a:.0f}°" if kind != "well" else "all round" for a in angles) + " |"
        )
        lines += ["", f"{kind}s: detected (named right){', Haar box px' if kind == 'face' else ''}", "", head]
        lines.append("| --- |" + " --- |" * len(angles))
        for distance in sorted({r["range_m"] for r in part["rows"]}):
            cells = []
            for angle in angles:
                row = next(
                    (r for r in part["rows"] if (r["range_m"], r["angle_deg"]) == (distance, angle)), None
                )
                if row is None:
                    cells.append("–")
                    continue
                text = f"{row['detected']:.2f}"
                if row["named_right"] is not None:
                    text += f" ({row['named_right']:.2f})"
                if row["face_box_px"] is not None:
                    text += f", {row['face_box_px']}"
                cells.append(text)
            lines.append(f"| {distance} | " + " | ".join(cells) + " |")
    return "\n".join(lines[1:])


def colours_table(results: dict) -> str:
    columns = {  # results key: column title
        "rings": "rings",
        "cylinders": "wells",
        "dim rings": "dim rings",
        "dim cylinders": "dim wells",
        "tinted": "tinted",
        "fresh": "fresh",
        "fresh dim": "fresh dim",
        "fresh tinted": "fresh tinted",
    }
    lines = [
        "| classifier | space | " + " | ".join(columns.values()) + " |",
        "| --- | --- |" + " --- |" * len(columns),
    ]
    for r in results["rows"]:
        cells = [f"{r[key]:.3f}" if key in r else "–" for key in columns]
        lines.append(f"| {r['classifier']} | {r['space']} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def results_page(rows: list[Row]) -> str:
    parts = [
        "# Measured results",
        "",
        "Written by `make report` (`bench/report.py`) from `bench/results/*.json`; do not edit by hand.",
        "Each bench prints its own table and writes its file; rerun the bench, then `make report`.",
        "The machine: a 2-core VM shared with other work, so wall times are pessimistic and CPU times are not.",
        "",
        "## Every figure",
        "",
        table(rows),
    ]
    faults = load("faults.json")
    if faults:
        parts += [
            "",
            "## Faults, per world",
            "",
            "`python3 bench/bench_faults.py --worlds WORLD --runs 5` (seeds 1–5; gen_4 one seed), 320 × 240, as fast as",
            "the CPU allows. A run re-measured after a fix replaces the earlier one (kept under `replaces` in",
            "`faults.json`). × fault-free compares medians within the same world.",
            "",
            fault_table(faults),
        ]
    paced = load("system.json")
    if paced:
        parts += [
            "",
            "## Where the CPU goes",
            "",
            "`python3 bench/bench_system.py`: the robot without the brain driving six goals, Kinect 640 × 480 at 10 Hz.",
            "",
            node_cpu_table(paced, load("system_unpaced.json")),
        ]
    worlds = load("navigation_worlds.json")
    if worlds:
        parts += [
            "",
            "## Navigation, per world",
            "",
            f"`python3 bench/bench_navigation.py {worlds.get('arguments', '--generated 10 --thin 5')}`,"
            f" {worlds['goals_per_world']} goals a world; the localiser runs on its 2.5 cm map, and each drive"
            " is replayed on the 5 cm map beside it.",
            "",
            navigation_table(worlds),
        ]
    study = load("localiser_study.json")
    if study:
        parts += [
            "",
            "## Localiser, where the error comes from",
            "",
            "`python3 bench/bench_localiser.py --record-traits DIR`: one 12-goal drive per world, replayed",
            "through the localiser on maps of three cell sizes ([navigation.md](navigation.md#where-the-error-comes-from)).",
            "",
            localiser_study_table(study),
        ]
    recognition = load("faces_recognition.json")
    if recognition:
        parts += [
            "",
            "## Face recognisers on held-out renders",
            "",
            "`python3 bench/bench_faces.py --part recognition`: per world, right per detection and strangers",
            "rejected (each person left out in turn); * marks what the node runs there (`recogniser: auto`:",
            "the CNN alone on procedural worlds, CNN + dlib where a gallery face is a photograph).",
            "",
            recognition_table(recognition),
        ]
    detect = load("detectability.json")
    if detect:
        parts += [
            "",
            "## Detectability",
            "",
            f"`python3 bench/bench_detectability.py`: one frame at each range (from the robot's centre) and angle"
            f" off the object's normal (a well: all round it), {detect['camera']}, on {worlds_text(detect['worlds'])};"
            " detected: share of clear views with a detection within 0.3 m; named: of those, the right person or"
            f" colour; frames to trust: the robustifier's {detect['robustifier_threshold']} detections at that rate"
            " ([perception.md](perception.md#detectability)).",
            "",
            detectability_table(detect),
        ]
    colours = load("colours.json")
    if colours:
        parts += [
            "",
            "## Colour classifiers",
            "",
            "`python3 bench/bench_colours.py`: held-out samples, the same worlds under darker light, and the"
            f" held-out means nudged by sd {colours.get('tint_sd_rgb', 3.0):g} RGB units (tinted); the same three"
            f" from fresh worlds {worlds_text([f'gen_{s}' for s in colours.get('fresh_seeds', [])])}; chosen:"
            f" {colours['chosen']['method']} in {colours['chosen']['space']}.",
            "",
            colours_table(colours),
        ]
    for name, title in (("mission.json", "Missions"), ("mission_audio.json", "Missions with spoken answers")):
        results = load(name)
        if results:
            parts += ["", f"## {title} (`{name}`)", "", mission_table(results)]
    sweep = load("sweep.json")
    if sweep and sweep.get("missions_run"):
        parts += [
            "",
            "## Sweep (`sweep.json`)",
            "",
            f"{sweep_count(sweep)}, success rate {sweep['success_rate']:.3f}, median "
            f"{seconds(sweep['sim_s_median_done'])}, p95 {seconds(sweep['sim_s_p95_done'])} (sim, of those DONE); "
            f"worlds {sweep_worlds(sweep)}, simulator seeds {', '.join(map(str, sweep['seeds']))},"
            f" faults {', '.join(sweep['faults'])}, at {sweep.get('commit', '')}; `python3 bench/sweep.py`"
            " ([sweep.md](sweep.md)).",
            "",
        ]
        parts += [f"- {f['key']}: {f['result']}: {f.get('reason')}" for f in sweep["failures"]] or [
            "No failures."
        ]
    return "\n".join(parts) + "\n"


def with_table(readme: str, rows: list[Row]) -> str:
    if BEGIN not in readme or END not in readme:
        raise ValueError(f"the page lacks the markers {BEGIN!r} and {END!r}")
    head, rest = readme.split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    return f"{head}{BEGIN}\n{table(rows)}\n{END}{tail}"


# each part's page in docs/ carries the rows of its parts, between the same markers as the README
PART_PAGES = {
    "simulator.md": ("simulator", "whole robot"),
    "navigation.md": ("localiser", "planner"),
    "perception.md": ("faces", "rings", "wells", "colours", "robustifier", "detectability"),
    "movement.md": ("movement", "exploration", "arm"),
    "brain.md": ("mission",),
    "faults.md": ("faults",),
    "speech.md": ("speech",),  # when its page has the markers
}


def wanted_files(rows: list[Row]) -> dict[Path, str]:
    """Every file report.py writes, with the text the results give."""
    wanted = {
        README: with_table(README.read_text(encoding="utf-8"), readme_rows(rows)),
        RESULTS_PAGE: results_page(rows),
    }
    for name, parts in PART_PAGES.items():
        page = RESULTS_PAGE.parent / name
        if page.is_file() and BEGIN in page.read_text(encoding="utf-8"):
            wanted[page] = with_table(page.read_text(encoding="utf-8"), [r for r in rows if r.part in parts])
    return wanted


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--check", action="store_true", help="write nothing; fail if a file is out of date")
    args = parser.parse_args(argv)
    rows = all_rows()
    wanted = wanted_files(rows)
    stale = [
        path
        for path, text in wanted.items()
        if not path.is_file() or path.read_text(encoding="utf-8") != text
    ]
    if args.check:
        for path in stale:
            print(f"{path.relative_to(ROOT)} is not what bench/results gives: run `make report`")
        return 1 if stale else 0
    for path in stale:
        path.write_text(wanted[path], encoding="utf-8")
        print(f"wrote {path.relative_to(ROOT)}")
    print(f"{len(rows)} figures from bench/results ({len(readme_rows(rows))} in the README)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
