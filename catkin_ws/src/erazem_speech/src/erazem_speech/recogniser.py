"""The robot's offline speech recogniser: pocketsphinx 5 with a choice of language model.

Pure library (no rospy). Modes, compared in bench/bench_speech.py:

- `generic`: pocketsphinx's own English trigram model and 134k-word dictionary (no grammar);
- `grammar`: a JSGF sentence grammar of the domain corpus (vocabulary.jsgf_grammar);
- `keywords`: keyword spotting of the answer words only (vocabulary.keyword_list);
- `domain_lm`: a bigram model of the domain corpus that backs off to every vocabulary word
  (vocabulary.arpa_bigram), so words may come in orders the corpus never had.

With `topic_models` (domain_lm only) there is also one bigram per question topic
(vocabulary.TOPICS: the answers to that question, greetings and fillers; no back-off to
other topics' words), and `recognise(..., topic=...)` decodes with the model of the
question that was asked: in the whole-domain model "yellow" in one voice came out as
"yeah nope", words of another question's answers.
"""

from __future__ import annotations

import os
import tempfile
import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from erazem_speech import vocabulary
from erazem_speech.pitch import median_pitch_hz
from erazem_voice.audio import SAMPLE_RATE, check_audio, to_int16

MODES = ("generic", "grammar", "keywords", "domain_lm")


class RecogniserError(RuntimeError):
    """pocketsphinx or its model is missing, or a model file is wrong; the message says which."""


@dataclass(frozen=True)
class ListenerNodeConfig:
    """The listener node's topics and confidence thresholds (config/listener.yaml documents each)."""

    audio_topic: str = "/speech/audio"
    heard_topic: str = "/speech/heard"
    unsure_topic: str = "/speech/heard_unsure"
    question_topic: str = "/greeter/say"
    sure_confidence: float = 0.65
    unsure_confidence: float = 0.3
    publish_empty: bool = True


@dataclass(frozen=True)
class RecogniserConfig:
    """How the listener recognises speech (config/listener.yaml documents each)."""

    mode: str = "domain_lm"
    keyword_threshold: float = 1e-3
    remove_noise: bool = False
    lm_discount: float = 0.5
    min_word_posterior: float = 0.0  # words the decoder is less sure of are dropped (0: keep all)
    topic_models: bool = True  # domain_lm: one model per question topic as well
    second_opinion_warp: float = 1.3  # > 0: a second decode with this vocal-tract warp (0: none)
    disagreement_confidence: float = 0.5  # the most confidence when the two decodes' values differ
    warp_above_hz: float = 190.0  # > 0: a voice pitched this high is decoded warped first (0: never)

    def __post_init__(self) -> None:
        if self.mode not in MODES:
            raise ValueError(f"recogniser mode must be one of {MODES}, not {self.mode!r}")


@dataclass(frozen=True)
class Recognition:
    """What was recognised: lower-case words ('' when nothing), the decoding time (wall s), and
    the confidence in it (answer_confidence; 0 when nothing was recognised)."""

    text: str
    seconds: float
    audio_s: float
    confidence: float = 0.0


def answer_confidence(words: Sequence[tuple[str, float]], answer_words: Iterable[str]) -> float:
    """How sure the decoder is of an answer, in [0, 1], from each word's lattice posterior.

    The least posterior of the words that carry the value (`answer_words`: a colour, "long",
    "yes"), capped by the mean posterior of all the words. Pocketsphinx gives no posterior for a
    whole utterance; a mumble forced into the topic's model comes out as one sure answer word among
    unsure ones ("my 0.02, to 0.09, judge 0.95, red 1.0, um 0.1"), which the mean catches, and an
    acoustically doubtful value word ("blue 0.37") the minimum. Measured in bench/bench_speech.py.
    """
    words = [(w, p) for w, p in words if w]
    if not words:
        return 0.0
    mean = sum(p for _, p in words) / len(words)
    keys = set(answer_words)
    carrying = [p for w, p in words if w in keys]
    return min(min(carrying, default=mean), mean)


def _model_path() -> Path:
    try:
        import pocketsphinx
    except ImportError as error:
        raise RecogniserError(
            "pocketsphinx is not installed (it is in requirements.txt: run `make setup`)"
        ) from error
    return Path(pocketsphinx.get_model_path()) / "en-us"


class Recogniser:
    """One pocketsphinx decoder, set up once; `recognise` takes one whole utterance at a time."""

    def __init__(self, config: RecogniserConfig | None = None, work_dir: Path | None = None):
        from pocketsphinx import Decoder

        self.config = config or RecogniserConfig()
        model = _model_path()
        self.work_dir = Path(work_dir or tempfile.mkdtemp(prefix="erazem_listener_"))
        self.work_dir.mkdir(parents=True, exist_ok=True)
        full_dict = model / "cmudict-en-us.dict"
        options: dict = {
            "hmm": str(model / "en-us"),
            "loglevel": "FATAL",
            "remove_noise": self.config.remove_noise,
            "samprate": SAMPLE_RATE,
        }
        mode = self.config.mode
        if mode == "generic":
            options.update(lm=str(model / "en-us.lm.bin"), dict=str(full_dict))
        else:
            options.update(lm=None, dict=str(self._write_dictionary(full_dict)))
            if mode == "grammar":
                options["jsgf"] = str(self._write("answers.gram", vocabulary.jsgf_grammar()))
            elif mode == "keywords":
                text = vocabulary.keyword_list(threshold=self.config.keyword_threshold)
                options["kws"] = str(self._write("keywords.kws", text))
            else:
                arpa = vocabulary.arpa_bigram(
                    extra_words=vocabulary.keywords(), discount=self.config.lm_discount
                )
                options["lm"] = str(self._write("answers.arpa", arpa))
        try:
            self.decoder = Decoder(**options)
            self.topics = (
                self._add_topic_models(self.decoder)
                if mode == "domain_lm" and self.config.topic_models
                else ()
            )
            self.second = None
            if self.config.second_opinion_warp > 0.0:
                warp = {"warp_type": "inverse_linear", "warp_params": f"{self.config.second_opinion_warp:g}"}
                self.second = Decoder(**options, **warp)
                if self.topics:
                    self._add_topic_models(self.second)
        except (RuntimeError, ValueError) as error:
            raise RecogniserError(f"pocketsphinx could not start in mode {mode!r}: {error}") from error
        self.default_search = self.decoder.current_search()
        self.answer_words = frozenset(vocabulary.keywords())

    def _add_topic_models(self, decoder) -> tuple[str, ...]:
        """One search per question topic, named after it (the whole-domain one stays the default)."""
        for topic in vocabulary.TOPICS:
            arpa = vocabulary.arpa_bigram(
                vocabulary.corpus(topic), extra_words=(), discount=self.config.lm_discount
            )
            decoder.add_lm_file(topic, str(self._write(f"answers_{topic}.arpa", arpa)))
        return vocabulary.TOPICS

    def _write(self, name: str, text: str) -> Path:
        path = self.work_dir / name
        path.write_text(text)
        return path

    def _write_dictionary(self, full_dict: Path) -> Path:
        # the value-carrying words with one pronunciation each, so that their posterior is whole
        lines, missing = vocabulary.subset_dictionary(
            full_dict.read_text(), vocabulary.vocabulary(), one_pronunciation=vocabulary.keywords()
        )
        if missing:
            raise RecogniserError(f"no pronunciation in {full_dict.name} for {', '.join(missing)}")
        return self._write("answers.dict", lines)

    def recognise(
        self, samples: np.ndarray, rate: int = SAMPLE_RATE, topic: str | None = None
    ) -> Recognition:
        """Decode one utterance (int16 or int16-scale floats) as an answer to a question of `topic`
        (None or a topic without its own model: the whole domain); AudioError for unusable sound."""
        check_audio(samples, rate)
        pcm = samples if samples.dtype == np.int16 else to_int16(samples)
        start = time.perf_counter()
        first, second = self._decoders_for(pcm, rate)
        text, words = self._decode(first, pcm, topic)
        confidence = answer_confidence(words, self.answer_words) if text else 0.0
        if second is not None and text:
            # vocal-tract length normalisation for high voices: where the two decodes hear different
            # values ("red" / "green" in en-us+f3), neither is sure
            _, other = self._decode(second, pcm, topic)
            if not same_values(words, other, self.answer_words):
                confidence = min(confidence, self.config.disagreement_confidence)
        return Recognition(
            text=text, seconds=time.perf_counter() - start, audio_s=len(pcm) / rate, confidence=confidence
        )

    def _decoders_for(self, pcm: np.ndarray, rate: int) -> tuple:
        """(the decoder whose words are taken, the second opinion or None): the warped one first
        for a voice pitched at or above `warp_above_hz` (a short vocal tract), else the plain one."""
        if self.second is None or self.config.warp_above_hz <= 0.0:
            return self.decoder, self.second
        pitch = median_pitch_hz(pcm, rate)
        if pitch is not None and pitch >= self.config.warp_above_hz:
            return self.second, self.decoder
        return self.decoder, self.second

    def _decode(self, decoder, pcm: np.ndarray, topic: str | None) -> tuple[str, list[tuple[str, float]]]:
        """(the recognised text, its words with their posteriors) of one decoder."""
        search = topic if topic in self.topics else self.default_search
        if decoder.current_search() != search:
            decoder.activate_search(search)
        decoder.start_utt()
        decoder.process_raw(pcm.astype("<i2").tobytes(), no_search=False, full_utt=True)
        decoder.end_utt()
        hyp = decoder.hyp()
        segments = list(decoder.seg() or ()) if hyp is not None else []
        words = [(seg.word.split("(")[0], float(seg.prob)) for seg in segments]
        words = [(w, p) for w, p in words if not w.startswith(("<", "["))]
        if self.config.mode == "keywords":
            # keyword spotting reports the keywords in the order they were spotted
            text = " ".join(seg.word for seg in segments)
        elif self.config.min_word_posterior > 0.0:
            text = " ".join(w for w, p in words if p >= self.config.min_word_posterior)
        else:
            text = hyp.hypstr if hyp is not None else ""
        text = " ".join(w.split("(")[0] for w in text.split() if not w.startswith(("<", "[")))
        return text, words


def same_values(
    words: Sequence[tuple[str, float]], other: Sequence[tuple[str, float]], answer_words: Iterable[str]
) -> bool:
    """True when two decodes of one utterance have the same value-carrying words, in order."""
    keys = set(answer_words)
    return [w for w, _ in words if w in keys] == [w for w, _ in other if w in keys]


GRADES = ("sure", "unsure", "rejected")


def grade(confidence: float, sure_at: float, unsure_at: float) -> str:
    """'sure' (confidence >= sure_at: taken as heard), 'unsure' (>= unsure_at: a yes/no that
    matters is confirmed, another answer asked again) or 'rejected' (not passed on)."""
    if not 0.0 <= unsure_at <= sure_at <= 1.0:
        raise ValueError(f"need 0 <= unsure_at <= sure_at <= 1, got {unsure_at} and {sure_at}")
    if confidence >= sure_at:
        return "sure"
    return "unsure" if confidence >= unsure_at else "rejected"


def default_work_dir() -> Path:
    """Where the listener writes its grammar and dictionary: $ROS_HOME/listener or a temp folder."""
    ros_home = os.environ.get("ROS_HOME")
    return Path(ros_home) / "listener" if ros_home else Path(tempfile.gettempdir()) / "erazem_listener"
