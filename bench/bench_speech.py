#!/usr/bin/env python3
"""Speech benchmark: how well the listener understands the simulated people, and how fast.

Every answer kind (preferences, colour, yes/no) in two wording sets, the simulator's own
phrasings (pybullet_bridge.people) and wordings it never produces, spoken by espeak-ng in the
people's voices, mixed with room noise at each SNR and recognised by each recogniser mode
(erazem_speech.recogniser.MODES). An answer is understood when brain.dialogue's parser gets the
true value from the recognised text, wrong when it gets another value (the dialogue acts on it),
missed when it gets none (the dialogue asks again); "within2" also counts the second try of a
missed answer (the re-ask: the next wording of the same kind and value, fresh noise) for the sim
phrasings. Non-answers (the simulator's mumbles, greetings, "what do you mean?") are
understood when no parser takes a value from them (wrong: a value the dialogue would act on).
Each answer is decoded with the
model of its question's topic, as the listener does (--no-topic-models: one model for all; a
non-answer gets the topics in turn). Latency is the decoding wall time per utterance on this machine. Prints a table, writes bench/results/speech.json.

    python3 bench/bench_speech.py                          # every mode, 30 / 20 / 10 dB
    python3 bench/bench_speech.py --modes domain_lm --snrs 20
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from dataclasses import asdict, replace
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "bench" / "results" / "speech.json"


def second_tries(recogniser, trials, cases, speech, seed):
    """For each sim trial missed (no value), one more try with the next case of the same kind and value."""
    import numpy as np
    from speech_eval import PARSERS, noisy, synthesise

    within = []
    for i, trial in enumerate(trials):
        if trial.outcome != "missed" or trial.case.wording != "sim":
            within.append(trial.outcome == "understood")  # a wrong answer is acted on, never re-asked
            continue
        same = [c for c in cases if c.kind == trial.case.kind and c.truth == trial.case.truth]
        again = same[(same.index(trial.case) + 1) % len(same)]
        key = f"{again.voice}|{again.text}"
        if key not in speech:
            speech[key] = synthesise(again.text, again.voice)
        rng = np.random.default_rng([seed, 7, i])
        heard = recogniser.recognise(noisy(speech[key], trial.snr, rng), topic=again.question_topic)
        within.append(PARSERS[again.kind](heard.text) == again.truth)
    return within


def main() -> int:
    from speech_eval import (
        QUESTION_KINDS,
        non_answer_cases,
        run_trials,
        sim_cases,
        summarise,
        unseen_cases,
    )

    from erazem_speech.recogniser import MODES, Recogniser, RecogniserConfig

    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--modes", nargs="*", default=list(MODES), choices=MODES)
    parser.add_argument("--snrs", type=float, nargs="*", default=[30.0, 20.0, 10.0])
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--keyword-threshold", type=float, default=None)
    parser.add_argument("--no-remove-noise", action="store_true", help="pocketsphinx's noise removal off")
    parser.add_argument("--min-word-posterior", type=float, default=0.0, help="drop less certain words")
    parser.add_argument(
        "--no-topic-models", action="store_true", help="domain_lm: one model for every question"
    )
    parser.add_argument("--out", type=Path, default=RESULTS, help=f"results JSON (default {RESULTS})")
    args = parser.parse_args()

    cases = sim_cases() + unseen_cases()
    non_answers = non_answer_cases()
    sims = [c for c in cases if c.wording == "sim"]
    speech: dict = {}
    rows = []
    print(
        f"{'mode':10} {'SNR':>4} {'kind':12} {'words':7} {'n':>3} {'underst':>7} {'wrong':>6} "
        f"{'missed':>6} {'within2':>7} {'med s':>6} {'max s':>6} {'xRT':>5}"
    )
    for mode in args.modes:
        config = RecogniserConfig(
            mode=mode,
            remove_noise=not args.no_remove_noise,
            min_word_posterior=args.min_word_posterior,
            topic_models=not args.no_topic_models,
        )
        if args.keyword_threshold is not None:
            config = replace(config, keyword_threshold=args.keyword_threshold)
        started = time.perf_counter()
        recogniser = Recogniser(config)
        load_s = time.perf_counter() - started
        for snr in args.snrs:
            trials = run_trials(recogniser, cases, [snr], seed=args.seed, speech=speech)
            sim_trials = [t for t in trials if t.case.wording == "sim"]
            within = second_tries(recogniser, sim_trials, sims, speech, args.seed)
            non = run_trials(recogniser, non_answers, [snr], seed=args.seed, speech=speech)
            s = summarise(non)
            rows.append(
                {
                    "mode": mode,
                    "snr_db": snr,
                    "kind": "non_answer",
                    "wording": "sim",
                    "within_two_tries": None,
                    "load_s": round(load_s, 2),
                    **asdict(s),
                }
            )
            print(
                f"{mode:10} {snr:4.0f} {'non-answers':12} {'sim':7} {s.n:3d} {s.understood:7.2f} "
                f"{s.wrong:6.2f}      -       - {s.latency_median_s:6.2f} {s.latency_max_s:6.2f} "
                f"{s.real_time_factor:5.2f}",
                flush=True,
            )
            for kind in (*QUESTION_KINDS, "all"):
                for wording in ("sim", "unseen", "all"):
                    group = [
                        t
                        for t in trials
                        if kind in ("all", t.case.kind) and wording in ("all", t.case.wording)
                    ]
                    s = summarise(group)
                    w2 = None
                    if wording == "sim":
                        flags = [f for t, f in zip(sim_trials, within) if kind in ("all", t.case.kind)]
                        w2 = sum(flags) / len(flags)
                    rows.append(
                        {
                            "mode": mode,
                            "snr_db": snr,
                            "kind": kind,
                            "wording": wording,
                            "within_two_tries": w2,
                            "load_s": round(load_s, 2),
                            **asdict(s),
                        }
                    )
                    w2s = f"{w2:7.2f}" if w2 is not None else "      -"
                    print(
                        f"{mode:10} {snr:4.0f} {kind:12} {wording:7} {s.n:3d} {s.understood:7.2f} "
                        f"{s.wrong:6.2f} {s.missed:6.2f} {w2s} {s.latency_median_s:6.2f} "
                        f"{s.latency_max_s:6.2f} {s.real_time_factor:5.2f}",
                        flush=True,
                    )
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(
        json.dumps(
            {
                "machine": {"host": platform.node(), "cpus": os.cpu_count(), "load": os.getloadavg()},
                "snrs_db": args.snrs,
                "modes": args.modes,
                "seed": args.seed,
                "remove_noise": not args.no_remove_noise,
                "min_word_posterior": args.min_word_posterior,
                "topic_models": not args.no_topic_models,
                "rows": rows,
            },
            indent=1,
        )
    )
    print(f"results in {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
