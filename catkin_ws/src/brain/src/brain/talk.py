"""Driving one `Conversation` with speech: say, wait for the reply, re-ask, ask the operator.

Pure (no rospy): the node passes in how to say a sentence, how to wait for
what `/speech/heard` brings, and how to ask the operator (terminal or
`/speech/manual`). Silence after the very first question means nobody heard
it (the robot stands too far or not facing the person): with `first_try` the
talk then ends at once, so the automaton can nudge the robot closer and ask
again, instead of bothering the operator about a person who never heard it.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass, field

from brain.automaton import TaskResult
from brain.dialogue import Conversation, Heard

SAVED_COUNTS = ("asked", "reasked", "manual")  # the "questions" of brain.json and summary.json


@dataclass
class TalkStats:
    """Questions said, re-asked and sent to the operator, over a whole mission."""

    asked: int = 0
    reasked: int = 0
    manual: int = 0
    confirmations: int = 0
    log: list[str] = field(default_factory=list)

    def counts(self) -> dict[str, int]:
        """The question counts the progress file keeps (brain.progress), so a respawned brain
        goes on counting instead of reporting only the questions it asked itself."""
        return {name: getattr(self, name) for name in SAVED_COUNTS}

    def restore(self, counts: dict) -> None:
        """Take back the counts of `counts()` saved by a predecessor; other keys are ignored."""
        for name in SAVED_COUNTS:
            if name in counts:
                setattr(self, name, int(counts[name]))


def _result_if_ended(outcome, replied: bool) -> TaskResult | None:
    """The talk's result when `outcome` ends it (answered or failed), else None; `replied`: the
    person said something during the talk (a failure is then not one of hearing)."""
    if outcome.status == "answered":
        return TaskResult(True, outcome.reason, outcome.value)
    if outcome.status == "failed":
        return TaskResult(False, outcome.reason, replied=replied)
    return None


def _heard(reply: str | Heard) -> Heard:
    """A reply from the listener as Heard (a plain string, from text mode, is sure)."""
    return reply if isinstance(reply, Heard) else Heard(reply)


def converse(
    kind: str,
    say: Callable[[str], None],
    wait_for_reply: Callable[[float], str | Heard | None],
    show_prompt: Callable[[str], None],
    wait_for_typed: Callable[[float], str | None],
    reply_timeout_s: float,
    manual_timeout_s: float,
    first_try: bool,
    stats: TalkStats,
    double_checked_colours: Iterable[str] = (),
    confirmed_when_unsure: Iterable[str] = (),
) -> TaskResult:
    """Ask one question of `kind` until answered or failed; the value is the parsed answer.

    After two failed spoken attempts the operator is asked (`show_prompt`, then typed
    answers through `wait_for_typed`) for `manual_timeout_s` in all (a typed answer waits in
    its queue while the person is heard); meanwhile the person is
    asked again aloud every other `reply_timeout_s`, and an answer they give counts
    too: a person who mumbles half the time is then understood before the operator
    time-out, instead of failing the mission whenever two replies in a row were mumbled.
    """
    conversation = Conversation(
        kind, double_checked_colours=double_checked_colours, confirmed_when_unsure=confirmed_when_unsure
    )
    sentence = conversation.next_utterance()
    stats.asked += 1
    replied = False  # whether the person said anything at all (TaskResult.replied)
    while True:
        say(sentence)
        reply = wait_for_reply(reply_timeout_s)
        if reply is None and first_try and conversation.spoken_failures == 0:
            return TaskResult(False, f"nobody answered within {reply_timeout_s:.0f} s")
        confirmations = conversation.confirmations
        if reply is None:
            outcome = conversation.on_timeout()
        else:
            replied = True
            reply = _heard(reply)
            outcome = conversation.on_heard(reply.text, reply.sure)
        stats.confirmations += conversation.confirmations - confirmations
        stats.log.append(f"{kind}: {reply!r} -> {outcome.status} ({outcome.reason})")
        if (result := _result_if_ended(outcome, replied)) is not None:
            return result
        if outcome.status == "ask_again":
            stats.reasked += 1
            sentence = outcome.say
            continue
        break
    if outcome.say:
        say(outcome.say)
    stats.manual += 1  # the operator's turn; the person is asked again between waits
    show_prompt(outcome.prompt)
    waited = 0.0  # sim s of the operator's turn so far: silent re-ask waits count too
    while True:
        typed = wait_for_typed(reply_timeout_s)
        waited += reply_timeout_s
        if typed is not None:
            outcome = conversation.on_manual(typed)
            stats.log.append(f"{kind} (operator): {typed!r} -> {outcome.status} ({outcome.reason})")
            if (result := _result_if_ended(outcome, replied)) is not None:
                return result
            stats.manual += 1
            show_prompt(outcome.prompt)
            waited = 0.0
            continue
        if waited >= manual_timeout_s:
            outcome = conversation.on_timeout()
            stats.log.append(f"{kind} (operator): None -> {outcome.status} ({outcome.reason})")
            return TaskResult(False, outcome.reason, replied=replied)
        stats.reasked += 1
        say(conversation.kind.reask)
        reply = wait_for_reply(reply_timeout_s)
        if reply is None:  # the whole wait went by (a reply ends it early, after a second or so)
            waited += reply_timeout_s
        else:
            replied = True
            reply = _heard(reply)
            outcome = conversation.on_heard(reply.text, reply.sure)
            stats.log.append(f"{kind} (while the operator is asked): {reply!r} -> {outcome.status}")
            if outcome.status == "answered":  # a failed spoken try leaves the operator's turn running
                return _result_if_ended(outcome, replied)
