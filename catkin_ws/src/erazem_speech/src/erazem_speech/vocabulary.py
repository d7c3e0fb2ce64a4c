"""What the robot expects people to say: the answer vocabulary, a domain corpus, and the
recogniser's language models made from them (a JSGF grammar, a bigram ARPA model, a keyword list).

Pure library (no rospy). The corpus is written from the robot's side, from the
questions it asks (brain.dialogue) and the words its parsers know; it is *not*
the simulator's answer templates (pybullet_bridge.people), so the measurement in
bench/bench_speech.py of wordings the corpus never saw is an honest one.
"""

from __future__ import annotations

import math
import re
from collections import Counter
from collections.abc import Iterable, Sequence
from itertools import product

from erazem_world.world import COLOURS, HAIRSTYLES

# The words that carry an answer (each understood by brain.dialogue's parsers; a unit test checks).
# The colours and hairstyles are the contract's labels themselves (erazem_world.world). The hair
# colours are the two labels and synonyms: "light" and "fair" are left out on purpose: with
# espeak-ng voices in noise "dark" was heard as "light" (a wrong answer, not a re-ask);
# bench/bench_speech.py measured the vocabulary.
HAIR_COLOUR_WORDS = ("dark", "bright", "blonde", "black", "brown", "brunette")
HAIRSTYLE_WORDS = HAIRSTYLES
COLOUR_WORDS = COLOURS
YES_WORDS = ("yes", "yeah", "sure", "certainly", "definitely", "absolutely", "okay")
NO_WORDS = ("no", "nope", "not", "never")

_PREFERENCE_PATTERNS = (
    "{s} {c} hair",
    "{c} {s} hair",
    "{c} hair {s}",
    "{c} and {s}",
    "{s} and {c}",
    "{c} hair and {s} please",
    "{s} hair and {c} please",
    "i like {s} {c} hair",
    "i like women with {s} {c} hair",
    "i like women with {c} hair worn {s}",
    "i prefer {s} {c} hair",
    "i prefer {c} hair and {s}",
    "i prefer women with {s} hair {c} if possible",
    "my type has {c} hair worn {s}",
    "she should have {s} {c} hair",
    "{s} hair {c} please",
)
_COLOUR_PATTERNS = (
    "{c}",
    "{c} please",
    "{c} definitely",
    "{c} of course",
    "my favourite colour is {c}",
    "my favourite is {c}",
    "i like {c}",
    "i love {c}",
    "i like {c} the most",
    "i love {c} the most",
    "it is {c}",
    "i think {c}",
)
_YES_NO_SENTENCES = (
    "yes",
    "no",
    "yes please",
    "no thank you",
    "no thanks",
    "yes i like her",
    "i like her",
    "no i do not like her",
    "i do not like her",
    "no not her",
    "not her",
    "yes she is the one",
    "she is the one",
    "she is beautiful",
    "yes she is beautiful",
    "she is not my type",
    "no she is not my type",
    "yes i will marry him",
    "i will marry him",
    "no i will not marry him",
    "i will not marry him",
    "yes i would love to",
    "i would love to",
    "of course",
    "of course yes",
    "of course not",
    "no way",
    "sure",
    "yeah",
    "nope",
    "certainly",
    "certainly not",
    "definitely",
    "definitely not",
    "absolutely",
    "absolutely not",
    "okay",
    "never",
)
_OTHER_SENTENCES = (
    "hello",
    "hi",
    "hi there",
    "good day",
    "sorry what do you mean",
    "i do not understand the question",
    "i do not see anybody to judge",
    "what",
    "pardon",
)
# Sounds people start an answer with: without them the model turns an "oh" or a "hmm" into an
# answer word ("oh yes" heard as "no yes", which is contradictory).
FILLERS = ("oh", "hmm", "um", "well")
# Sounds without words that people make instead of an answer, alone or two in a row ("um hmm"),
# and letter names: the simulator's espeak voices read a written mumble ("uhm... mmh") as "oom em em
# aitch". With only the one-word fillers a topic model had no path for such a sound but an answer,
# and that mumble in en-us+f4 was heard sure as "blue please" 9 times in 30 (bench/bench_speech.py).
HESITATIONS = ("mm", "uh", "hm", "mhm", "er", "ah", "ooh")
HESITATION_PAIRS = tuple(
    f"{a} {b}" for a in ("um", "uh", "hmm", "mm", "ooh") for b in ("hmm", "mm", "uh", "um") if a != b
)
LETTER_SOUNDS = tuple(f"{a} {b}" for a in ("m", "h", "r") for b in ("m", "h", "r"))


# The topics of the robot's questions: the listener decodes an answer with its question's model.
TOPICS = ("preferences", "colour", "yes_no")


def topic_sentences(topic: str) -> list[str]:
    """The corpus sentences that answer a question of one topic (lower case, no punctuation)."""
    if topic == "preferences":
        return [
            p.format(s=s, c=c)
            for p, s, c in product(_PREFERENCE_PATTERNS, HAIRSTYLE_WORDS, HAIR_COLOUR_WORDS)
        ]
    if topic == "colour":
        return [p.format(c=c) for p, c in product(_COLOUR_PATTERNS, COLOUR_WORDS)]
    if topic == "yes_no":
        return list(_YES_NO_SENTENCES) + [f"{f} {s}" for f in FILLERS for s in _YES_NO_SENTENCES[:2]]
    raise ValueError(f"unknown question topic {topic!r}; topics are {TOPICS}")


def corpus(topic: str | None = None) -> list[str]:
    """The domain corpus (lower case, no punctuation): every topic's answers, or one topic's,
    with the sentences any question may get instead of an answer (greetings, 'what?', fillers)."""
    sentences = [s for t in (TOPICS if topic is None else (topic,)) for s in topic_sentences(t)]
    return sentences + non_answer_sentences()


def non_answer_sentences() -> list[str]:
    """What any question may get instead of an answer: greetings, 'what?', fillers, mumbles."""
    return [*_OTHER_SENTENCES, *FILLERS, *HESITATIONS, *HESITATION_PAIRS, *LETTER_SOUNDS]


def question_topic(question: str) -> str | None:
    """The topic of a question the robot asked (its own words on /greeter/say), None for a
    sentence that asks nothing (an announcement). Hair before colour: "which hair colour"."""
    words = set(tokens(question))
    if "hair" in words or "hairstyle" in words:
        return "preferences"
    if words & {"colour", "color", "favourite", "favorite"}:
        return "colour"
    if "?" in question or {"yes", "or", "no"} <= words:
        return "yes_no"
    return None


def keywords() -> list[str]:
    """The answer-carrying words, for keyword spotting and the vocabulary (no duplicates)."""
    words = HAIR_COLOUR_WORDS + HAIRSTYLE_WORDS + COLOUR_WORDS + YES_WORDS + NO_WORDS
    return list(dict.fromkeys(words))


def tokens(sentence: str) -> list[str]:
    """Lower-case words of a sentence."""
    return re.findall(r"[a-z']+", sentence.lower())


def vocabulary(sentences: Iterable[str] | None = None) -> list[str]:
    """The sorted words of the corpus and the keywords."""
    words = {w for s in (corpus() if sentences is None else sentences) for w in tokens(s)}
    return sorted(words | set(keywords()))


# --- JSGF: the corpus as a sentence grammar ----------------------------------------------------


def jsgf_grammar(sentences: Sequence[str] | None = None, name: str = "answers") -> str:
    """A JSGF grammar whose public rule is exactly the corpus' sentences."""
    alternatives = sorted({" ".join(tokens(s)) for s in (corpus() if sentences is None else sentences)})
    body = "\n    | ".join(alternatives)
    return f"#JSGF V1.0;\ngrammar {name};\npublic <answer> =\n      {body}\n    ;\n"


# --- a bigram language model in ARPA format ----------------------------------------------------


def arpa_bigram(
    sentences: Sequence[str] | None = None,
    extra_words: Iterable[str] = (),
    discount: float = 0.5,
) -> str:
    """A back-off bigram model of the sentences (absolute discounting, Katz back-off weights).

    Every word of `extra_words` is in the unigrams (count 0 + add-one), so a keyword may be heard
    in any order and in sentences the corpus does not have.
    """
    if not 0.0 < discount < 1.0:
        raise ValueError(f"discount must be in (0, 1), not {discount}")
    sents = [["<s>", *tokens(s), "</s>"] for s in (corpus() if sentences is None else sentences)]
    unigram_counts = Counter(w for s in sents for w in s[1:])
    for word in extra_words:
        unigram_counts.setdefault(word, 0)
    bigram_counts = Counter((a, b) for s in sents for a, b in zip(s, s[1:]))
    total = sum(unigram_counts.values()) + len(unigram_counts)
    p_uni = {w: (c + 1) / total for w, c in unigram_counts.items()}
    history_counts = Counter(a for s in sents for a in s[:-1])
    followers: dict[str, list[str]] = {}
    for a, b in bigram_counts:
        followers.setdefault(a, []).append(b)
    p_bi: dict[tuple[str, str], float] = {}
    backoff: dict[str, float] = {}
    for a, bs in followers.items():
        c_a = history_counts[a]
        for b in bs:
            p_bi[(a, b)] = (bigram_counts[(a, b)] - discount) / c_a
        left = discount * len(bs) / c_a
        seen_uni = sum(p_uni[b] for b in bs)
        backoff[a] = left / max(1.0 - seen_uni, 1e-12)
    lines = ["\\data\\", f"ngram 1={len(p_uni) + 1}", f"ngram 2={len(p_bi)}", "", "\\1-grams:"]
    lines.append(f"-99.0000 <s> {math.log10(backoff.get('<s>', 1.0)):.4f}")
    for w in sorted(p_uni):
        bo = f" {math.log10(backoff[w]):.4f}" if w in backoff else ""
        lines.append(f"{math.log10(p_uni[w]):.4f} {w}{bo}")
    lines += ["", "\\2-grams:"]
    lines += [f"{math.log10(p):.4f} {a} {b}" for (a, b), p in sorted(p_bi.items())]
    lines += ["", "\\end\\", ""]
    return "\n".join(lines)


# --- keyword spotting --------------------------------------------------------------------------


def keyword_list(words: Iterable[str] | None = None, threshold: float = 1e-3) -> str:
    """A pocketsphinx keyword file: one 'word /threshold/' a line."""
    return "".join(f"{w} /{threshold:g}/\n" for w in (keywords() if words is None else words))


# --- a pronunciation dictionary limited to the vocabulary ---------------------------------------


def subset_dictionary(
    full_dictionary: str, words: Iterable[str], one_pronunciation: Iterable[str] = ()
) -> tuple[str, list[str]]:
    """(the lines of a CMU dictionary for the words, alternates 'word(2)' included; missing words).

    The words of `one_pronunciation` keep only their first pronunciation: pocketsphinx's lattice
    gives each pronunciation its own posterior, so a word with two ("white": W AY T and HH W AY T)
    never looks sure, its probability split between them ("white" taken sure in 12 of 40 answers
    in five voices at 20 dB with both, 34 of 40 with one: docs/speech.md)."""
    wanted = set(words)
    single = set(one_pronunciation)
    found: set[str] = set()
    lines = []
    for line in full_dictionary.splitlines():
        head = line.split(" ", 1)[0]
        base = head.split("(", 1)[0]
        if base in wanted and not (base in single and head != base):
            lines.append(line)
            found.add(base)
    return "\n".join(lines) + "\n", sorted(wanted - found)
