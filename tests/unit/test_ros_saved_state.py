"""A respawned node resumes only what its own launch saved (erazem_ros.saved_state)."""

import pytest

from erazem_ros.saved_state import saved_by_this_launch, tagged


def test_a_tagged_record_is_this_launchs_and_keeps_its_fields():
    record = tagged({"starts": 2}, "run-a")
    assert record == {"starts": 2, "run_id": "run-a"}
    assert saved_by_this_launch(record, "run-a")


@pytest.mark.parametrize(
    "record", [None, "run-a", ["run-a"], {}, {"starts": 2}, {"run_id": "run-b"}, {"run_id": None}]
)
def test_nothing_else_is(record):
    assert not saved_by_this_launch(record, "run-a")
