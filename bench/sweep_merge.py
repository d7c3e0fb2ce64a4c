"""Folding sweeps into one table: the newest row per mission, what it replaced kept beside it.

A sweep of 51 missions takes 6-9 hours on two cores, so a results table is built over several
sittings and commits: a fresh range here, a re-run after a fix there. `merge_rows` keeps the
newest row per mission key and moves the row it replaced (its commit, result and sim time) into
the new row's `earlier_runs`, so a world that was run again after a fix stays marked as such.
`commit_summary` says which commit ran which worlds ("c5fd8fd (gen_1027-1032: a note)"), the
line the results tables print as the sweep's source.
"""

from __future__ import annotations

from collections.abc import Iterable

GENERATED = "gen_"
"""How a mission key names a generated world (`gen_1023__none__s1__640x480`)."""
EARLIER_FIELDS = ("commit", "result", "sim_s", "reason")
"""What a replaced row leaves in its successor's `earlier_runs`."""


def world_of(row: dict) -> str:
    """The world part of a row's key: `default`, `gen_1023`, a world file's name."""
    return row["key"].split("__")[0]


def world_order(world: str) -> tuple[int, int, str]:
    """The default world first, then generated worlds by seed, then the others by name."""
    if world == "default":
        return (0, 0, "")
    name = world.replace(":", "_", 1)  # a key's `gen_7` or a spec's `gen:7`
    if name.startswith(GENERATED) and name[len(GENERATED) :].isdigit():
        return (1, int(name[len(GENERATED) :]), "")
    return (2, 0, world)


def same_run(a: dict, b: dict) -> bool:
    """Whether two rows are one mission run: equal, or with the same run folder, commit and wall
    time (a row measured again from its bag keeps those)."""
    keys = ("commit", "run_folder", "wall_s")
    return a == b or (a.get("run_folder") is not None and all(a.get(k) == b.get(k) for k in keys))


def merge_rows(older: Iterable[dict], newer: Iterable[dict]) -> list[dict]:
    """The rows of both, one per key: `newer`'s where both have one. A replaced row that was a
    different run goes, with its own earlier runs, into the newer row's `earlier_runs` (oldest
    first). Sorted by world (world_order), then key."""
    by_key = {row["key"]: row for row in older}
    for row in newer:
        old = by_key.get(row["key"])
        if old is not None:
            earlier = list(old.get("earlier_runs", []))
            if not same_run(old, row):
                earlier.append({k: old.get(k) for k in EARLIER_FIELDS})
            kept = [run for run in row.get("earlier_runs", []) if run not in earlier]
            row = {**row, "earlier_runs": earlier + kept} if earlier + kept else row
        by_key[row["key"]] = row
    return sorted(by_key.values(), key=lambda r: (world_order(world_of(r)), r["key"]))


def world_ranges(worlds: Iterable[str]) -> str:
    """`default, gen_1021-1025, gen_1030`: runs of consecutive generated seeds as ranges."""
    ordered = sorted(dict.fromkeys(worlds), key=world_order)
    parts: list[str] = []
    run: list[int] = []

    def close() -> None:
        if run:
            parts.append(f"{GENERATED}{run[0]}" + (f"-{run[-1]}" if len(run) > 1 else ""))
            run.clear()

    for world in ordered:
        kind, seed, _ = world_order(world)
        if kind == 1 and run and seed == run[-1] + 1:
            run.append(seed)
            continue
        close()
        if kind == 1:
            run.append(seed)
        else:
            parts.append(world)
    close()
    return ", ".join(parts)


def commit_summary(rows: list[dict], notes: dict[str, str] | None = None) -> str:
    """Which commit ran which worlds, in the order the rows first name each commit:
    `c5fd8fd (gen_1027-1032: note)`; worlds whose row replaced an earlier run are listed again
    as re-runs. One commit and no note: just the commit."""
    notes = notes or {}
    groups: dict[str, list[dict]] = {}
    for row in rows:
        groups.setdefault(str(row.get("commit") or "unknown"), []).append(row)
    if (
        len(groups) == 1
        and not any(notes.get(c) for c in groups)
        and not any(r.get("earlier_runs") for r in rows)
    ):
        return next(iter(groups))
    parts = []
    for commit, mine in groups.items():
        text = world_ranges(world_of(r) for r in mine)
        rerun = [world_of(r) for r in mine if r.get("earlier_runs")]
        if len(rerun) == len(mine):
            text = f"re-runs of {text}"
        elif rerun:
            text += f"; re-runs of {world_ranges(rerun)}"
        if notes.get(commit):
            text += f": {notes[commit]}"
        parts.append(f"{commit} ({text})")
    return ", ".join(parts)


def union(lists: Iterable[Iterable]) -> list:
    """The items of every list, each once, in the order first met."""
    return list(dict.fromkeys(item for items in lists for item in items))


def merge_tables(tables: list[dict]) -> tuple[list[dict], dict]:
    """Sweep tables (sweep.json's, oldest first) as one: their rows merged (`merge_rows`, the
    later table's row winning) and the meta for `write_results`: the union of worlds, faults,
    seeds and camera sizes, the grid they span, every table's commit notes, and the newest
    table's machine and limits. Its `commit` is left to `commit_summary`."""
    rows: list[dict] = []
    for table in tables:
        rows = merge_rows(rows, table.get("missions", []))
    worlds = sorted(union(t.get("worlds", []) for t in tables), key=world_order)
    axes = {name: union(t.get(name, []) for t in tables) for name in ("faults", "seeds", "camera")}
    newest = tables[-1]
    meta = {
        "commit": "",
        "machine": newest.get("machine"),
        "worlds": worlds,
        "generated_seeds": [world_order(w)[1] for w in worlds if world_order(w)[0] == 1],
        **axes,
        "real_time_factor_asked": newest.get("real_time_factor_asked"),
        "time_limit_s": newest.get("time_limit_s"),
        "grid_size": len(worlds) * len(axes["faults"]) * len(axes["seeds"]) * len(axes["camera"]),
        "commit_notes": {k: v for t in tables for k, v in t.get("commit_notes", {}).items()},
    }
    meta["complete"] = len(rows) >= meta["grid_size"]
    return rows, meta
