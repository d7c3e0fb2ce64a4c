"""The brain's dialogue: understanding free answers, and the ask / re-ask / manual conversation."""

import itertools
from pathlib import Path

import pytest
import yaml

from brain.dialogue import (
    GARGAMEL_JUDGE_QUESTION,
    GARGAMEL_JUDGE_REASK,
    GARGAMEL_PREFERENCES_QUESTION,
    GARGAMEL_PREFERENCES_REASK,
    KINDS,
    MANUAL_ANNOUNCEMENT,
    NOT_HEARD_PREFIX,
    QUESTION_KINDS,
    WOMAN_COLOUR_CONFIRM,
    WOMAN_COLOUR_QUESTION,
    WOMAN_COLOUR_REASK,
    WOMAN_MARRY_QUESTION,
    WOMAN_MARRY_REASK,
    Conversation,
    Preferences,
    is_greeting,
    is_mumble,
    is_not_understood,
    non_answer_reason,
    parse_colour,
    parse_preferences,
    parse_yes_no,
)
from erazem_world.world import COLOURS
from pybullet_bridge.people import (
    COLOUR_TEMPLATES,
    DISLIKES_TEMPLATES,
    GREETING_TEMPLATES,
    LIKES_TEMPLATES,
    MARRY_TEMPLATES,
    MUMBLE_TEMPLATES,
    NOBODY_TO_JUDGE,
    NOT_UNDERSTOOD_TEMPLATES,
    PREFERENCE_TEMPLATES,
    REFUSE_TEMPLATES,
    _fill,
    gargamel_intent,
    woman_intent,
)

NON_ANSWERS = GREETING_TEMPLATES + NOT_UNDERSTOOD_TEMPLATES + MUMBLE_TEMPLATES + (NOBODY_TO_JUDGE,)

# --- every reply the simulated people produce --------------------------------------------------

SIM_PREFERENCES = [
    (_fill(template, colour=colour, style=style), Preferences(colour, style))
    for template, colour, style in itertools.product(
        PREFERENCE_TEMPLATES, ("bright", "dark"), ("long", "short")
    )
]
SIM_COLOURS = [
    (_fill(template, colour=colour), colour)
    for template, colour in itertools.product(COLOUR_TEMPLATES, COLOURS)
]
SIM_YES_NO = [(text, True) for text in LIKES_TEMPLATES + MARRY_TEMPLATES] + [
    (text, False) for text in DISLIKES_TEMPLATES + REFUSE_TEMPLATES
]


@pytest.mark.parametrize(("text", "expected"), SIM_PREFERENCES)
def test_every_simulated_preference_reply(text, expected):
    assert parse_preferences(text) == expected


@pytest.mark.parametrize(("text", "expected"), SIM_COLOURS)
def test_every_simulated_colour_reply(text, expected):
    assert parse_colour(text) == expected


@pytest.mark.parametrize(("text", "expected"), SIM_YES_NO)
def test_every_simulated_yes_no_reply(text, expected):
    assert parse_yes_no(text) is expected


@pytest.mark.parametrize("text", NON_ANSWERS)
def test_simulated_non_answers_answer_nothing(text):
    assert non_answer_reason(text) is not None
    assert parse_yes_no(text) is None
    assert parse_colour(text) is None
    assert parse_preferences(text) is None


def test_nobody_to_judge_is_not_a_no():
    """'I do not see anybody to judge.' means the picture was not shown, not a rejection."""
    assert non_answer_reason(NOBODY_TO_JUDGE) == "nobody_to_judge"
    assert parse_yes_no(NOBODY_TO_JUDGE) is None


@pytest.mark.parametrize("text", GREETING_TEMPLATES + ("Hey robot", "Good morning to you", "Hello, hello!"))
def test_greetings(text):
    assert is_greeting(text)
    assert non_answer_reason(text) == "greeting"


@pytest.mark.parametrize(
    "text", MUMBLE_TEMPLATES + ("", "...", "hmm", "erm... uh", "ooh mm", "m m h m h r m")
)
def test_mumbles(text):
    assert is_mumble(text)


@pytest.mark.parametrize("text", NOT_UNDERSTOOD_TEMPLATES + ("Pardon?", "What?", "Could you repeat that?"))
def test_not_understood(text):
    assert is_not_understood(text)


@pytest.mark.parametrize(
    "text", ["Hello, yes I like her", "Hi, my favourite colour is red", "Oh yes", "her", "Good hair"]
)
def test_answers_are_not_greetings_or_mumbles(text):
    assert not is_greeting(text)
    assert not is_mumble(text)


# --- wordings the simulator never produces --------------------------------------------------------


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("blonde and short", ("bright", "short")),
        ("I'm into brunettes with long hair", ("dark", "long")),
        ("short hair, fair", ("bright", "short")),
        ("Long, black hair", ("dark", "long")),
        ("A blond with a bob", ("bright", "short")),
        ("Golden hair, lengthy", ("bright", "long")),
        ("cropped raven hair", ("dark", "short")),
        ("Light, shorter hair", ("bright", "short")),
        ("Brown hair, longer rather than shorter", None),  # both hairstyles said: ambiguous
        ("dark long", ("dark", "long")),  # the terse manual form
        ("not short, dark", ("dark", "long")),  # a denied hairstyle means the other one
        ("not short dark hair", ("dark", "long")),  # the denial covers only the next attribute word
        ("I do not like short hair, I like blondes", ("bright", "long")),
        ("No blondes, long hair please", ("dark", "long")),
        ("I like long dark hair, not blonde", ("dark", "long")),
        ("long or short, blonde", None),
        ("dark hair", None),  # hairstyle missing
        ("long hair", None),  # hair colour missing
        ("long dark hair, no, long blonde hair", None),  # contradictory colours
        ("I like women", None),
    ],
)
def test_free_preference_wordings(text, expected):
    assert parse_preferences(text) == (Preferences(*expected) if expected else None)


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("Crimson, definitely", "red"),
        ("navy", "blue"),
        ("Light blue", "blue"),
        ("dark green", "green"),
        ("My favourite color is white", "white"),
        ("blue, not red", "blue"),
        ("Not red but blue", "blue"),
        ("I do not like black, I prefer yellow", "yellow"),
        ("Gold", "yellow"),
        ("red or blue", None),
        ("I like all colours", None),
        ("not red", None),
        ("purple", None),
    ],
)
def test_free_colour_wordings(text, expected):
    assert parse_colour(text) == expected


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("of course", True),
        ("absolutely", True),
        ("definitely", True),
        ("sure", True),
        ("Yeah, why not", True),
        ("I do", True),
        ("I like her", True),
        ("She is the one", True),
        ("I would love to", True),
        ("Yes, I don't mind", True),
        ("y", True),
        ("no way", False),
        ("not her", False),
        ("nope", False),
        ("definitely not", False),
        ("Absolutely not!", False),
        ("Of course not", False),
        ("I do not like her", False),
        ("not my type", False),
        ("no, thank you", False),
        ("Oh no", False),
        ("No, no, no", False),
        ("I don't think so", False),
        ("She is not beautiful", False),
        ("I'd never marry him", False),
        ("Not in a million years", False),
        ("n", False),
        ("I am not sure", None),
        ("I like her, but I do not love her", None),
        ("Yes... no", None),
        ("The weather is nice", None),
    ],
)
def test_free_yes_no_wordings(text, expected):
    assert parse_yes_no(text) is expected


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("Yes, I have no doubt", True),
        ("Yes, no problem", True),
        ("Yes, she has no flaws", True),
        ("Yes, nothing would make me happier, no question", True),
        ("No, I would not say yes to him", False),
        ("No, she is beautiful but not my type", False),
        ("No, I do not think she is lovely", False),
        ("Hmm, no, she is not my type", False),
        ("well no she is not my type", False),  # a recogniser's words: no commas
        ("blue no she is not my type", False),
        ("so no i do not like her", False),
        ("yes she has no flaws", True),
    ],
)
def test_a_no_inside_a_yes_does_not_flip_it_and_vice_versa(text, expected):
    assert parse_yes_no(text) is expected


def test_parametrized_phrasings_number_at_least_forty():
    assert len(SIM_PREFERENCES) + len(SIM_COLOURS) + len(SIM_YES_NO) + len(NON_ANSWERS) >= 40


# --- the robot's questions reach the simulated person as meant -----------------------------------


@pytest.mark.parametrize(
    ("question", "intent"),
    [
        (GARGAMEL_PREFERENCES_QUESTION, "preferences"),
        (GARGAMEL_PREFERENCES_REASK, "preferences"),
        (f"{NOT_HEARD_PREFIX} {GARGAMEL_PREFERENCES_QUESTION}", "preferences"),
        (GARGAMEL_JUDGE_QUESTION, "judge"),
        (GARGAMEL_JUDGE_REASK, "judge"),
        (f"{NOT_HEARD_PREFIX} {GARGAMEL_JUDGE_QUESTION}", "judge"),
    ],
)
def test_questions_to_gargamel_have_the_intended_intent(question, intent):
    assert gargamel_intent(question) == intent


@pytest.mark.parametrize(
    ("question", "intent"),
    [
        (WOMAN_COLOUR_QUESTION, "colour"),
        (WOMAN_COLOUR_REASK, "colour"),
        (f"{NOT_HEARD_PREFIX} {WOMAN_COLOUR_QUESTION}", "colour"),
        (WOMAN_MARRY_QUESTION, "marry"),
        (WOMAN_MARRY_REASK, "marry"),
        (f"{NOT_HEARD_PREFIX} {WOMAN_MARRY_QUESTION}", "marry"),
    ],
)
def test_questions_to_women_have_the_intended_intent(question, intent):
    assert woman_intent(question) == intent


@pytest.mark.parametrize("kind", KINDS)
def test_every_question_kind_is_understood_by_its_listener(kind):
    spec = QUESTION_KINDS[kind]
    intent = gargamel_intent if spec.listener == "gargamel" else woman_intent
    assert intent(spec.question) == kind == intent(spec.reask)


def test_manual_announcement_is_no_question_to_anybody():
    """Said once the operator is asked: a person who hears it must not take it as a question."""
    assert gargamel_intent(MANUAL_ANNOUNCEMENT) not in ("preferences", "judge")
    assert woman_intent(MANUAL_ANNOUNCEMENT) not in ("colour", "marry")


# --- the conversation -----------------------------------------------------------------------------


def test_answered_at_first_try():
    talk = Conversation("preferences")
    assert talk.next_utterance() == GARGAMEL_PREFERENCES_QUESTION
    outcome = talk.on_heard("I like women with long dark hair")
    assert outcome.status == "answered"
    assert outcome.value == Preferences("dark", "long")
    assert talk.done and talk.answered_by == "speech" and talk.asked == 1


def test_ask_again_after_a_mumble_then_answered():
    talk = Conversation("colour")
    outcome = talk.on_heard("mmhm... hrm")
    assert outcome.status == "ask_again"
    assert outcome.say == WOMAN_COLOUR_REASK == talk.next_utterance()
    assert "mumble" in outcome.reason
    outcome = talk.on_heard("I love green")
    assert (outcome.status, outcome.value) == ("answered", "green")


@pytest.mark.parametrize("reply", ["Hello", "Sorry, what do you mean?", "The weather is nice today"])
def test_greeting_not_understood_and_unparseable_are_failed_attempts(reply):
    talk = Conversation("marry")
    outcome = talk.on_heard(reply)
    assert outcome.status == "ask_again" and outcome.say == WOMAN_MARRY_REASK
    assert talk.spoken_failures == 1 and talk.failures == [outcome.reason]


def test_timeout_asks_again_with_the_question():
    talk = Conversation("judge")
    outcome = talk.on_timeout()
    assert outcome.status == "ask_again"
    assert outcome.say == f"{NOT_HEARD_PREFIX} {GARGAMEL_JUDGE_QUESTION}"
    assert "time-out" in outcome.reason


def test_nobody_to_judge_asks_again_and_says_why():
    talk = Conversation("judge")
    outcome = talk.on_heard(NOBODY_TO_JUDGE)
    assert outcome.status == "ask_again" and outcome.say == GARGAMEL_JUDGE_REASK
    assert "picture was not shown" in outcome.reason


def test_two_failures_go_manual_then_a_typed_answer_is_accepted():
    talk = Conversation("judge")
    assert talk.on_heard("Hi there").status == "ask_again"
    outcome = talk.on_timeout()
    assert outcome.status == "ask_manual" and talk.asked == 2
    assert outcome.say == MANUAL_ANNOUNCEMENT == talk.next_utterance()
    assert "yes or no" in outcome.prompt
    assert "2 failed spoken attempts" in outcome.reason
    bad = talk.on_manual("dunno")
    assert bad.status == "ask_manual" and not talk.done
    outcome = talk.on_manual("no")
    assert (outcome.status, outcome.value) == ("answered", False)
    assert talk.answered_by == "manual"


def test_a_late_spoken_answer_is_still_accepted_in_the_manual_phase():
    talk = Conversation("colour")
    talk.on_heard("uhm... mmh")
    assert talk.on_heard("hrm... mm").status == "ask_manual"
    assert talk.on_heard("Hello").status == "ask_manual"
    assert talk.on_heard("I like red the most").value == "red"


def test_manual_timeout_fails_with_a_reason():
    talk = Conversation("preferences")
    talk.on_timeout()
    talk.on_timeout()
    outcome = talk.on_timeout()
    assert outcome.status == "failed"
    assert "manual time-out" in outcome.reason and "2 failed spoken attempts" in outcome.reason
    assert talk.done and talk.value is None
    with pytest.raises(RuntimeError):
        talk.on_heard("dark long")


def test_too_many_bad_typed_answers_fail():
    talk = Conversation("colour", max_spoken_attempts=1, max_manual_attempts=2)
    assert talk.on_timeout().status == "ask_manual"
    assert talk.on_manual("purple").status == "ask_manual"
    outcome = talk.on_manual("pink")
    assert outcome.status == "failed" and "pink" in outcome.reason


def test_conversation_rejects_unknown_kind():
    with pytest.raises(ValueError, match="unknown question kind"):
        Conversation("weather")
    with pytest.raises(ValueError):
        Preferences("red", "long")


def test_a_recognisers_certainly_no_is_a_no():
    assert parse_yes_no("certainly no") is False  # heard for "Certainly not" (bench_speech, en-us+f4)
    assert parse_yes_no("absolutely no") is False
    assert parse_yes_no("certainly") is True


def test_a_sure_yes_is_taken_at_once_without_a_confirmation():
    talk = Conversation("marry")
    outcome = talk.on_heard("yes i will marry him", sure=True)
    assert (outcome.status, outcome.value, talk.confirmations) == ("answered", True, 0)


def test_an_unsure_yes_is_repeated_and_confirmed_by_an_agreeing_reply():
    talk = Conversation("judge")
    outcome = talk.on_heard("oh yes she is the one", sure=False)
    assert outcome.status == "ask_again" and talk.confirmations == 1
    assert outcome.say == "I understood yes: you like her. To be sure, do you like her, yes or no?"
    assert gargamel_intent(outcome.say) == "judge"
    outcome = talk.on_heard("yes i like her", sure=False)
    assert (outcome.status, outcome.value, talk.spoken_failures) == ("answered", True, 0)


def test_an_unsure_no_to_the_marriage_is_corrected_by_a_sure_yes():
    talk = Conversation("marry")
    outcome = talk.on_heard("um no is the is", sure=False)
    assert outcome.say.startswith("I understood no: you will not marry Gargamel.")
    assert woman_intent(outcome.say) == "marry"
    outcome = talk.on_heard("of course yes", sure=True)
    assert (outcome.status, outcome.value) == ("answered", True)
    assert "corrected" in outcome.reason


def test_an_unsure_confirmation_that_disagrees_is_a_failed_attempt_then_the_operator():
    talk = Conversation("marry")
    talk.on_heard("yes", sure=False)
    outcome = talk.on_heard("no", sure=False)
    assert (outcome.status, outcome.say, talk.spoken_failures) == ("ask_again", WOMAN_MARRY_REASK, 1)
    talk.on_heard("no", sure=False)
    assert talk.on_heard("mmhm... hrm").status == "ask_manual"


def test_an_unsure_colour_is_not_taken_but_asked_again_in_other_words():
    talk = Conversation("colour")
    outcome = talk.on_heard("i love green", sure=False)
    assert (outcome.status, outcome.say, talk.value) == ("ask_again", WOMAN_COLOUR_REASK, None)
    assert "low confidence" in outcome.reason
    assert talk.on_heard("i love red").value == "red"


def test_unsure_colours_are_never_taken_even_when_two_agree_only_a_sure_one_answers():
    talk = Conversation("colour")
    talk.on_heard("blue um it", sure=False)  # a mumble, heard as a colour
    outcome = talk.on_heard("blue definitely", sure=False)  # "Black, definitely" misheard the same
    assert (outcome.status, talk.value) == ("ask_manual", None)
    outcome = talk.on_heard("my favourite colour is blue", sure=False)
    assert outcome.status == "ask_manual" and talk.value is None
    outcome = talk.on_heard("black definitely")
    assert (outcome.status, outcome.value, talk.answered_by) == ("answered", "black", "speech")


def test_unsure_preferences_that_agree_are_not_taken_either():
    talk = Conversation("preferences")
    talk.on_heard("dark long", sure=False)
    assert talk.on_heard("dark and long", sure=False).status == "ask_manual" and talk.value is None


def test_a_sure_colour_the_recogniser_confuses_is_checked_by_a_second_sure_reply():
    talk = Conversation("colour", double_checked_colours=("blue",))
    checking = talk.on_heard("i love blue", sure=True)
    assert checking.status == "ask_again" and checking.say == WOMAN_COLOUR_CONFIRM.format(answer="blue")
    assert woman_intent(checking.say) == "colour"
    assert talk.spoken_failures == 0 and talk.confirmations == 1
    assert talk.on_heard("blue definitely", sure=False).status == "ask_again"  # unsure: no check
    answered = talk.on_heard("my favourite colour is blue", sure=True)
    assert answered.status == "answered" and answered.value == "blue"

    # "I love black" heard sure as blue, then her black heard sure: taken
    talk = Conversation("colour", double_checked_colours=("blue",))
    talk.on_heard("i love blue", sure=True)
    assert talk.on_heard("black definitely", sure=True).value == "black"

    # other colours, and text (nothing double-checked), are taken at once
    assert Conversation("colour", double_checked_colours=("blue",)).on_heard("red", sure=True).value == "red"
    assert Conversation("colour").on_heard("i love blue", sure=True).value == "blue"


def _configured_colour_conversation() -> Conversation:
    """A colour conversation with brain.yaml's settings, as the brain node makes it for audio."""
    params = yaml.safe_load((Path(__file__).parents[2] / "catkin_ws/src/brain/config/brain.yaml").read_text())
    return Conversation(
        "colour",
        double_checked_colours=params["double_checked_colours"],
        confirmed_when_unsure=params["confirmed_when_unsure"],
    )


def test_an_unsure_colour_it_never_mishears_is_confirmed_by_the_next_reply():
    # en-us+f3, 20 dB (bench_speech seed 3): "My favourite colour is red", then "I love red", both
    # heard right at 0.50 (the warped decode disagreed); before, the operator was asked
    talk = _configured_colour_conversation()
    outcome = talk.on_heard("my favourite colour is red", sure=False)
    assert (outcome.status, outcome.say) == ("ask_again", WOMAN_COLOUR_CONFIRM.format(answer="red"))
    assert talk.spoken_failures == 0 and talk.confirmations == 1
    outcome = talk.on_heard("i love red", sure=False)
    assert (outcome.status, outcome.value) == ("answered", "red") and "confirmed" in outcome.reason
    # en-us+f4's black, heard right but unsure twice in other words
    talk = _configured_colour_conversation()
    talk.on_heard("i like black the most", sure=False)
    assert talk.on_heard("my favourite colour is black", sure=False).value == "black"


def test_a_confirmation_that_disagrees_is_a_failed_attempt_and_blue_or_green_is_never_confirmed():
    talk = _configured_colour_conversation()
    talk.on_heard("i love red", sure=False)
    outcome = talk.on_heard("i love green", sure=False)  # f3's red, heard as green
    assert (outcome.status, outcome.say, talk.spoken_failures) == ("ask_again", WOMAN_COLOUR_REASK, 1)
    assert talk.on_heard("i love green", sure=False).status == "ask_manual" and talk.value is None
    # gen_1021: a mumble heard as "blue um it", then "Black, definitely" heard as "blue definitely"
    talk = _configured_colour_conversation()
    assert talk.on_heard("blue um it", sure=False).say == WOMAN_COLOUR_REASK
    assert talk.on_heard("blue definitely", sure=False).status == "ask_manual" and talk.value is None
    # while the operator is asked, an unsure black is still confirmed by the next reply
    talk.on_heard("i like black the most", sure=False)
    assert talk.on_heard("black definitely", sure=False).value == "black"


def test_without_a_list_no_unsure_colour_is_confirmed():
    talk = Conversation("colour")
    talk.on_heard("i love red", sure=False)
    assert talk.on_heard("i love red", sure=False).status == "ask_manual" and talk.value is None
