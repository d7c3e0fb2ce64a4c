"""converse(): the spoken question, re-asking, the operator fallback and the nudge signal."""

from brain.dialogue import GARGAMEL_PREFERENCES_QUESTION, MANUAL_ANNOUNCEMENT, WOMAN_COLOUR_QUESTION
from brain.talk import TalkStats, converse


def talk(kind, replies, typed=(), first_try=False):
    said, prompts = [], []
    replies, typed = list(replies), list(typed)

    stats = TalkStats()
    result = converse(
        kind,
        said.append,
        lambda timeout: replies.pop(0) if replies else None,
        prompts.append,
        lambda timeout: typed.pop(0) if typed else None,
        reply_timeout_s=5.0,
        manual_timeout_s=30.0,
        first_try=first_try,
        stats=stats,
    )
    return result, said, prompts, stats


def test_answered_at_the_first_question():
    result, said, prompts, stats = talk("preferences", ["I like women with long dark hair"])
    assert result.success and (result.value.hair_colour, result.value.hairstyle) == ("dark", "long")
    assert said == [GARGAMEL_PREFERENCES_QUESTION] and not prompts
    assert (stats.asked, stats.reasked, stats.manual) == (1, 0, 0)


def test_a_mumble_and_a_greeting_make_it_ask_again_then_the_operator_answers():
    result, said, prompts, stats = talk("colour", ["mmhm... hrm", "Hello"], typed=["green"])
    assert result.success and result.value == "green"
    assert said[0] == WOMAN_COLOUR_QUESTION and said[-1] == MANUAL_ANNOUNCEMENT and len(said) == 3
    assert len(prompts) == 1 and stats.reasked == 1 and stats.manual == 1


def test_silence_on_a_first_try_ends_at_once_so_the_robot_can_step_closer():
    result, said, prompts, _ = talk("marry", [], first_try=True)
    assert not result.success and "nobody answered" in result.reason
    assert len(said) == 1 and not prompts and not result.replied


def test_a_talk_that_fails_says_whether_the_person_replied():
    """A closer step helps a person who did not hear, not one who answered unclearly."""
    mumbled, _, _, _ = talk("colour", ["mmhm... hrm"] * 50, first_try=True)
    assert not mumbled.success and mumbled.replied
    silent, _, _, _ = talk("colour", [], first_try=False)
    assert not silent.success and not silent.replied


def test_nobody_answers_and_nobody_types_fails_with_a_reason():
    result, said, prompts, stats = talk("judge", [])
    assert not result.success and "manual time-out" in result.reason
    assert len(prompts) == 1 and stats.manual == 1


def test_a_reply_after_silence_is_still_understood():
    result, _, _, stats = talk("marry", [None, "No way"])
    assert result.success and result.value is False and stats.reasked == 1


def test_while_the_operator_is_asked_the_person_is_asked_again_and_their_answer_counts():
    # two mumbles send it to the operator, who does not type; the person is re-asked between waits
    result, said, prompts, stats = talk("judge", ["mmhm... hrm", "hrrm", None, "Yes, I like her"])
    assert result.success and result.value is True
    assert said[2] == MANUAL_ANNOUNCEMENT and len(said) == 5, (
        said
    )  # question, re-ask, announcement, 2 re-asks
    assert len(prompts) == 1 and stats.manual == 1


def test_the_operator_time_out_bounds_the_re_asking():
    result, said, prompts, stats = talk("judge", ["mmhm... hrm"] * 50)
    assert not result.success and "manual time-out" in result.reason
    # 30 s of operator time in 5 s typed waits; a mumble ends its re-ask's wait within a second
    # or so, which is not counted: 5 re-asks between the 6 waits, then the time-out
    assert len(said) == 3 + 5 and len(prompts) == 1


def test_silent_re_asks_count_towards_the_operator_time_out():
    """Each silent re-ask waits its whole reply time-out: counted, or the operator's turn lasts
    twice manual_timeout_s (it did: 116 s of a 60 s time-out in a benchmark mission)."""
    result, said, prompts, stats = talk("judge", ["mmhm... hrm", "hrrm"])
    assert not result.success and "manual time-out" in result.reason
    # typed and silent spoken 5 s waits alternate: 3 re-asks, the time-out after 35 s
    assert len(said) == 3 + 3 and len(prompts) == 1


def test_the_question_counts_are_saved_and_taken_back_by_a_respawned_brain():
    _, _, _, stats = talk("colour", ["mmhm... hrm", "Hello"], typed=["green"])
    counts = stats.counts()
    assert counts == {"asked": 1, "reasked": 1, "manual": 1}
    again = TalkStats()
    again.restore({**counts, "confirmations": 5, "log": ["not a count"]})
    assert again.counts() == counts and again.confirmations == 0 and again.log == []
    again.restore({"asked": 4})  # a count the file lacks keeps its value
    assert again.counts() == {"asked": 4, "reasked": 1, "manual": 1}
