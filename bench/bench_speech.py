#!/usr/bin/env python3
"""Speech benchmark: does the robot act on what people said, per voice, at 20 and 10 dB?

Every answer (the simulator's own phrasings, pybullet_bridge.people, and wordings it never
produces) is spoken by espeak-ng in every voice of its speaker's role, mixed with room noise and
recognised as the listener does (erazem_speech/config/listener.yaml: the question's topic model,
the confidence and its two thresholds). Each answer then runs through brain.dialogue's own
Conversation: a sure answer is taken, an unsure one is asked again (in other words: the next
wording of the same value, fresh noise), an unsure yes/no or colour of brain.yaml's
confirmed_when_unsure is confirmed, a sure colour of its double_checked_colours checked, and two
failures go to the operator. Reported per voice and SNR:

- first: the first reply's value taken and right / taken and wrong (`wrong1`: sure but wrong);
- within2: the right value taken before the operator is asked (two spoken tries; a confirmation
  is one more turn), `wrong`: the dialogue ends on a wrong value, `manual`: the operator is asked;
- non-answers (mumbles, greetings, "what do you mean?") in every voice: `valued`, the share heard
  sure with a value for the question asked (what the dialogue would act on); `any value`, sure
  with a value for any question (a "love" heard for a colour question counts here, not there).

Targets (issue 39): at 20 dB wrong <= 0.5 %, non-answers valued <= 3 %, within2 >= 0.97 for the
sim phrasings; at 10 dB wrong <= 1 %. Writes bench/results/speech.json.

    python3 bench/bench_speech.py                  # 20 and 10 dB, seed 1
    python3 bench/bench_speech.py --snrs 20 --seeds 1 2 3
    python3 bench/bench_speech.py --set second_opinion_warp=0 --out /tmp/speech.json  # a variant
    python3 bench/bench_speech.py --dialogue "confirmed_when_unsure=[]" --out /tmp/speech.json
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from collections import defaultdict
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "bench" / "results" / "speech.json"
LISTENER_YAML = ROOT / "catkin_ws/src/erazem_speech/config/listener.yaml"
# the dialogue's settings, as the brain node loads them (--dialogue overrides them)
BRAIN = yaml.safe_load((ROOT / "catkin_ws/src/brain/config/brain.yaml").read_text())
DIALOGUE_SETTINGS = ("double_checked_colours", "confirmed_when_unsure")


def overrides(items: list[str]) -> dict:
    """NAME=VALUE command-line items (the value in YAML) as a dict, for --set and --dialogue."""
    return {name: yaml.safe_load(value) for name, value in (item.split("=", 1) for item in items)}


class Ear:
    """The listener's decision for one utterance: (text, 'sure' | 'unsure' | 'rejected')."""

    def __init__(self, recogniser, sure_at: float, unsure_at: float):
        self.recogniser, self.sure_at, self.unsure_at = recogniser, sure_at, unsure_at
        self.seconds: list[float] = []

    def hear(self, samples, topic):
        from erazem_speech.recogniser import grade

        result = self.recogniser.recognise(samples, topic=topic)
        self.seconds.append(result.seconds)
        how = grade(result.confidence, self.sure_at, self.unsure_at) if result.text else "rejected"
        return result.text, how


def dialogue(ear, case, others, say, rng, snr, settings):
    """Run brain.dialogue's Conversation (with `settings`, DIALOGUE_SETTINGS) on a spoken case:
    ('right' | 'wrong' | 'manual', turns)."""
    from speech_eval import noisy

    from brain.dialogue import Conversation

    kind = {"preferences": "preferences", "colour": "colour"}.get(case.kind)
    kind = kind or ("judge" if case.voice.variant == "en-us+m3" else "marry")
    talk = Conversation(kind, **settings)
    replies = [case, *others]
    for turn, reply in enumerate(replies[:4], start=1):
        text, how = ear.hear(noisy(say(reply), snr, rng), case.question_topic)
        outcome = talk.on_heard("" if how == "rejected" else text, sure=how == "sure")
        if outcome.status == "answered":
            return ("right" if outcome.value == case.truth else "wrong"), turn
        if outcome.status != "ask_again":
            return "manual", turn
    return "manual", len(replies)


def main() -> int:
    from speech_eval import PARSERS, in_every_voice, noisy, non_answer_cases, sim_cases, unseen_cases

    from erazem_speech.recogniser import Recogniser, RecogniserConfig
    from erazem_voice.voices import synthesise

    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--snrs", type=float, nargs="*", default=[20.0, 10.0])
    parser.add_argument("--seeds", type=int, nargs="*", default=[1])
    parser.add_argument("--out", type=Path, default=RESULTS, help=f"results JSON (default {RESULTS})")
    parser.add_argument(
        "--set", nargs="*", default=[], metavar="NAME=VALUE", help="override listener.yaml values (YAML)"
    )
    parser.add_argument(
        "--dialogue",
        nargs="*",
        default=[],
        metavar="NAME=VALUE",
        help=f"override brain.yaml's dialogue settings {', '.join(DIALOGUE_SETTINGS)} (YAML)",
    )
    args = parser.parse_args()
    settings = {name: BRAIN[name] for name in DIALOGUE_SETTINGS}
    for name, value in overrides(args.dialogue).items():
        if name not in settings:
            parser.error(f"--dialogue {name}: not one of {', '.join(DIALOGUE_SETTINGS)}")
        settings[name] = value

    params = yaml.safe_load(LISTENER_YAML.read_text())
    params.update(overrides(args.set))
    fields = RecogniserConfig.__dataclass_fields__
    config = RecogniserConfig(**{k: v for k, v in params.items() if k in fields})
    started = time.perf_counter()
    ear = Ear(Recogniser(config), float(params["sure_confidence"]), float(params["unsure_confidence"]))
    load_s = time.perf_counter() - started
    answers = in_every_voice(sim_cases() + unseen_cases())
    non_answers = in_every_voice(non_answer_cases())
    speech: dict = {}

    def say(case):
        key = (case.voice, case.text)
        if key not in speech:
            speech[key] = synthesise(case.text, case.voice)
        return speech[key]

    counts: dict = defaultdict(lambda: defaultdict(int))
    # (snr, colour read) -> {"sure_right": n, "unsure_wrong": n, ...}: the colour questions' first
    # readings by value and grade, what brain.yaml's double_checked_colours and
    # confirmed_when_unsure rest on (a non-answer read as a colour is wrong)
    readings: dict = defaultdict(lambda: defaultdict(int))

    def count_reading(snr: float, text: str, how: str, truth: object) -> None:
        colour = PARSERS["colour"](text) if how != "rejected" else None
        if colour is not None:
            readings[(snr, colour)][f"{how}_{'right' if colour == truth else 'wrong'}"] += 1

    for snr in args.snrs:
        for seed in args.seeds:
            rng = np.random.default_rng([seed, int(round(snr * 10))])
            for case in answers:
                same = [
                    c
                    for c in answers
                    if (c.kind, c.truth, c.voice, c.wording)
                    == (case.kind, case.truth, case.voice, case.wording)
                ]
                k = same.index(case)
                others = same[k + 1 :] + same[:k] or [case]
                text, how = ear.hear(noisy(say(case), snr, rng), case.question_topic)
                value = PARSERS[case.kind](text) if how == "sure" else None
                if case.kind == "colour":
                    count_reading(snr, text, how, case.truth)
                end, turns = dialogue(ear, case, others, say, rng, snr, settings)
                for key in ((snr, case.voice.variant, case.wording), (snr, "all", case.wording)):
                    c = counts[key]
                    c["n"] += 1
                    c["first_right"] += value == case.truth
                    c["first_wrong"] += value is not None and value != case.truth
                    c[end] += 1
                    c["turns"] += turns
            for case in non_answers:
                text, how = ear.hear(noisy(say(case), snr, rng), case.question_topic)
                sure = how == "sure"
                if case.question_topic == "colour":
                    count_reading(snr, text, how, None)
                for key in ((snr, case.voice.variant, "non_answer"), (snr, "all", "non_answer")):
                    counts[key]["n"] += 1
                    counts[key]["valued"] += sure and PARSERS[case.question_topic](text) is not None
                    counts[key]["valued_any"] += sure and PARSERS["non_answer"](text) is not None
                    counts[key]["unsure"] += how == "unsure"
    rows = []
    print(
        f"{'SNR':>4} {'voice':9} {'words':10} {'n':>4} {'first':>6} {'wrong1':>7} {'within2':>7} {'wrong':>7} {'manual':>6} {'turns':>5} {'valued':>6} {'any':>6}"
    )
    for (snr, voice, wording), c in sorted(
        counts.items(), key=lambda kv: (-kv[0][0], kv[0][1] != "all", kv[0][1], kv[0][2])
    ):
        n = c["n"]
        row = {"snr_db": snr, "voice": voice, "wording": wording, "n": n}
        if wording == "non_answer":
            row.update(valued=c["valued"] / n, valued_any=c["valued_any"] / n, unsure=c["unsure"] / n)
            print(
                f"{snr:4.0f} {voice:9} {wording:10} {n:4d} {'':>6} {'':>7} {'':>7} {'':>7} {'':>6} {'':>5} "
                f"{row['valued']:6.3f} {row['valued_any']:6.3f}"
            )
        else:
            row.update(
                first_right=c["first_right"] / n,
                first_wrong=c["first_wrong"] / n,
                within_two_tries=c["right"] / n,
                wrong=c["wrong"] / n,
                manual=c["manual"] / n,
                mean_turns=c["turns"] / n,
            )
            print(
                f"{snr:4.0f} {voice:9} {wording:10} {n:4d} {row['first_right']:6.3f} {row['first_wrong']:7.4f} "
                f"{row['within_two_tries']:7.3f} {row['wrong']:7.4f} {row['manual']:6.3f} {row['mean_turns']:5.2f}"
            )
        rows.append(row)
    grades = ("sure_right", "sure_wrong", "unsure_right", "unsure_wrong")
    colour_readings = [
        {"snr_db": snr, "colour": colour, **{g: tally[g] for g in grades}}
        for (snr, colour), tally in sorted(readings.items(), key=lambda kv: (-kv[0][0], kv[0][1]))
    ]
    print("colour questions' first readings (and non-answers), by the colour read:")
    print(f"{'SNR':>4} {'colour':7} {'sure right':>10} {'wrong':>6} {'unsure right':>12} {'wrong':>6}")
    for r in colour_readings:
        print(
            f"{r['snr_db']:4.0f} {r['colour']:7} {r['sure_right']:10d} {r['sure_wrong']:6d} "
            f"{r['unsure_right']:12d} {r['unsure_wrong']:6d}"
        )
    latency = sorted(ear.seconds)
    summary = {
        "decodes": len(latency),
        "median_s": latency[len(latency) // 2],
        "max_s": latency[-1],
        "load_s": round(load_s, 2),
    }
    print(f"decoding: {summary}")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(
        json.dumps(
            {
                "machine": {"host": platform.node(), "cpus": os.cpu_count(), "load": os.getloadavg()},
                "snrs_db": args.snrs,
                "seeds": args.seeds,
                "listener": params,
                "dialogue": settings,
                "latency": summary,
                "rows": rows,
                "colour_readings": colour_readings,
            },
            indent=1,
        )
    )
    print(f"results in {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
