"""State a node keeps for its respawned self, tagged with the launch that saved it.

roslaunch sets `/run_id` once per launch, and a node it respawns (`respawn="true"`)
sees the same one, while a master that outlived its launch still holds what another
launch saved. The nodes that keep such a record (the localiser's `~last_pose`, the
robustifiers' `~starts`, the movement controller's `~wander_plan`, the brain's
progress file) tag it here and ask here whether a record is theirs to resume.
"""

from __future__ import annotations

RUN_ID_KEY = "run_id"


def tagged(record: dict, run_id: str) -> dict:
    """`record` with the launch's run id added, as it is saved."""
    return {**record, RUN_ID_KEY: run_id}


def saved_by_this_launch(record: object, run_id: str) -> bool:
    """Whether `record` is a saved dict tagged with `run_id` (False for None, another launch's, or junk)."""
    return isinstance(record, dict) and record.get(RUN_ID_KEY) == run_id
