"""The recogniser's language: the domain corpus, its words, and the JSGF / ARPA / keyword files."""

import re
import sys
from collections import defaultdict
from pathlib import Path

import pytest

from brain.dialogue import Preferences, parse_colour, parse_preferences, parse_yes_no
from erazem_speech import vocabulary
from erazem_world.world import COLOURS, HAIR_COLOURS, HAIRSTYLES
from support import REPO_ROOT

sys.path.insert(0, str(REPO_ROOT / "bench"))
from speech_eval import UNSEEN  # noqa: E402

from pybullet_bridge import people


def test_every_answer_word_is_understood_by_the_brains_parsers():
    for colour in vocabulary.HAIR_COLOUR_WORDS:
        for style in vocabulary.HAIRSTYLE_WORDS:
            assert parse_preferences(f"{style} {colour} hair") is not None, (style, colour)
    for colour in vocabulary.COLOUR_WORDS:
        assert parse_colour(colour) == colour
    for word in vocabulary.YES_WORDS:
        assert parse_yes_no(word) is True, word
    for word in ("no", "nope", "never"):
        assert parse_yes_no(word) is False, word


def test_the_answer_words_hold_every_label_of_the_contract():
    """The recogniser can hear each value a person may answer with (the labels come from the
    world format, as the brain's do, so a new colour cannot be missing from one of them)."""
    assert vocabulary.COLOUR_WORDS == COLOURS and vocabulary.HAIRSTYLE_WORDS == HAIRSTYLES
    assert set(HAIR_COLOURS) <= set(vocabulary.HAIR_COLOUR_WORDS)
    for word in vocabulary.HAIR_COLOUR_WORDS:
        assert parse_preferences(f"long {word} hair").hair_colour in HAIR_COLOURS


def test_corpus_is_lower_case_words_and_has_every_kind():
    sentences = vocabulary.corpus()
    assert all(re.fullmatch(r"[a-z' ]+", s) for s in sentences)
    assert "i like women with long dark hair" in sentences
    assert "my favourite colour is green" in sentences
    assert "yes" in sentences and "no" in sentences


def test_the_measurement_wordings_are_not_the_simulators_and_mostly_new_to_the_corpus():
    from speech_eval import sim_cases

    sim = {" ".join(vocabulary.tokens(c.text)) for c in sim_cases()}
    corpus = set(vocabulary.corpus())
    unseen = [" ".join(vocabulary.tokens(text)) for items in UNSEEN.values() for text, _ in items]
    assert not set(unseen) & sim
    # short answers ("red", "sure") are in the corpus on purpose; the sentences are not
    assert sum(u not in corpus for u in unseen) >= 2 * len(unseen) // 3


def test_the_simulators_templates_are_not_copied_wholesale():
    """The corpus was written from the robot's side: some simulator phrasings are new to it."""
    corpus = set(vocabulary.corpus())
    sim = [people.COLOUR_TEMPLATES[2].format(Colour="Red", colour="red")] + list(people.DISLIKES_TEMPLATES)
    assert any(" ".join(vocabulary.tokens(s)) not in corpus for s in sim)


def test_every_vocabulary_word_has_a_pronunciation():
    import pocketsphinx

    full = (Path(pocketsphinx.get_model_path()) / "en-us" / "cmudict-en-us.dict").read_text()
    lines, missing = vocabulary.subset_dictionary(full, vocabulary.vocabulary())
    assert missing == []
    assert any(line.startswith("dark ") for line in lines.splitlines())
    _, missing = vocabulary.subset_dictionary(full, ["dark", "zzqx"])
    assert missing == ["zzqx"]


def test_words_asked_to_keep_one_pronunciation_lose_their_alternates_only():
    full = "the DH AH\nthe(2) DH IY\nwhite W AY T\nwhite(2) HH W AY T\nwhiten W AY T AH N\n"
    lines, missing = vocabulary.subset_dictionary(full, ["the", "white"], one_pronunciation=["white"])
    assert lines.splitlines() == ["the DH AH", "the(2) DH IY", "white W AY T"]
    assert missing == []


def test_jsgf_grammar_holds_each_sentence_once():
    grammar = vocabulary.jsgf_grammar(["Yes, please", "no", "yes please"])
    assert grammar.startswith("#JSGF V1.0;")
    assert grammar.count("yes please") == 1 and "| yes please" in grammar or "      no" in grammar


def _parse_arpa(text: str):
    uni, bi = {}, {}
    section = None
    for line in text.splitlines():
        if line.startswith("\\1-grams"):
            section = 1
        elif line.startswith("\\2-grams"):
            section = 2
        elif line.startswith("\\") or not line.strip() or line.startswith("ngram"):
            continue
        elif section == 1:
            parts = line.split()
            uni[parts[1]] = (float(parts[0]), float(parts[2]) if len(parts) > 2 else 0.0)
        elif section == 2:
            p, a, b = line.split()
            bi[(a, b)] = float(p)
    return uni, bi


def test_arpa_bigram_is_a_proper_distribution_for_every_history():
    uni, bi = _parse_arpa(vocabulary.arpa_bigram(["yes please", "no", "yes"], extra_words=["maybe"]))
    assert "maybe" in uni and uni["<s>"][0] == -99.0
    assert sum(10**p for w, (p, _) in uni.items() if w != "<s>") == pytest.approx(1.0, abs=1e-3)
    seen = defaultdict(dict)
    for (a, b), p in bi.items():
        seen[a][b] = 10**p
    for history, followers in seen.items():
        backoff = 10 ** uni[history][1]
        unseen = sum(10**p for w, (p, _) in uni.items() if w not in followers and w != "<s>")
        assert sum(followers.values()) + backoff * unseen == pytest.approx(1.0, abs=2e-3), history
    assert 10 ** bi[("<s>", "yes")] == pytest.approx((2 - 0.5) / 3, rel=1e-3)


def test_arpa_rejects_a_bad_discount():
    with pytest.raises(ValueError):
        vocabulary.arpa_bigram(["yes"], discount=1.0)


def test_keyword_list_has_one_threshold_a_line():
    text = vocabulary.keyword_list(["long", "dark"], threshold=1e-3)
    assert text == "long /0.001/\ndark /0.001/\n"
    assert len(vocabulary.keyword_list().splitlines()) == len(vocabulary.keywords())


def test_preference_values_of_the_corpus_are_right():
    assert parse_preferences("i prefer short blonde hair") == Preferences("bright", "short")


def test_every_topic_model_has_two_part_mumbles_that_carry_no_value():
    from brain.dialogue import parse_colour, parse_preferences, parse_yes_no

    for topic in vocabulary.TOPICS:
        assert {"um hmm", "mm uh", "mhm", "ooh", "m h"} <= set(vocabulary.corpus(topic)), topic
    for sentence in vocabulary.non_answer_sentences():
        assert all(parse(sentence) is None for parse in (parse_colour, parse_preferences, parse_yes_no)), (
            sentence
        )


def test_each_of_the_robots_questions_has_the_topic_of_its_answers():
    from brain.dialogue import MANUAL_ANNOUNCEMENT, NOT_HEARD_PREFIX, QUESTION_KINDS

    expected = {"preferences": "preferences", "colour": "colour", "judge": "yes_no", "marry": "yes_no"}
    for name, kind in QUESTION_KINDS.items():
        assert vocabulary.question_topic(kind.question) == expected[name], kind.question
        assert vocabulary.question_topic(kind.reask) == expected[name], kind.reask
        assert vocabulary.question_topic(f"{NOT_HEARD_PREFIX} {kind.question}") == expected[name]
    assert vocabulary.question_topic(MANUAL_ANNOUNCEMENT) is None  # asks nothing: keeps the topic


def test_a_topic_corpus_has_its_answers_and_the_non_answers_but_no_other_answers():
    colour = set(vocabulary.corpus("colour"))
    assert "my favourite colour is yellow" in colour and "pardon" in colour and "hmm" in colour
    words = {w for s in colour for w in vocabulary.tokens(s)}
    assert not words & {"yeah", "nope", "long", "brunette", "marry"}
    whole = vocabulary.corpus()
    assert sorted(whole) == sorted(
        [s for t in vocabulary.TOPICS for s in vocabulary.topic_sentences(t)]
        + list(vocabulary._OTHER_SENTENCES)
        + list(vocabulary.FILLERS)
        + list(vocabulary.HESITATIONS)
        + list(vocabulary.HESITATION_PAIRS)
        + list(vocabulary.LETTER_SOUNDS)
    )
    with pytest.raises(ValueError, match="topic"):
        vocabulary.corpus("weather")
