"""Colour classifier benchmark: methods x colour spaces on held-out ring and well samples.

Like the student team's comparison: kNN (k = 3/5/7), decision
trees, random forests, naive Bayes and linear SVMs in RGB, HSV and Lab,
trained on the samples of the training worlds (erazem_colour/models/
colour_samples.npz, written by `make models-colours`) and tested on the
held-out worlds' rings and wells, and on a dim set rendered here: the same
held-out worlds under lighting darker than any training view (ambient 0.3 to
0.55, no lamps), to see which method degrades gracefully, and on the held-out
means nudged by a few RGB units (a grey that is not exactly grey). The same three
sets rendered from fresh worlds (`--fresh-seeds`, generator seeds no colour model or
choice has seen) check that the choice holds beyond the held-out worlds it was made on.
Prints a table and writes bench/results/colours.json.
"""

from __future__ import annotations

import argparse
import copy
import json
import sys
import time
from pathlib import Path

import numpy as np
from colour_samples import generate_samples

from erazem_colour.classifier import ColourClassifier
from erazem_colour.features import SPACES
from erazem_colour.samples import load_config, load_samples

RESULTS = Path(__file__).resolve().parent / "results" / "colours.json"
CANDIDATES = [
    ("knn, k = 3", "knn", 3),
    ("knn, k = 5", "knn", 5),
    ("knn, k = 7", "knn", 7),
    ("decision tree", "decision_tree", 0),
    ("random forest", "random_forest", 0),
    ("naive bayes", "naive_bayes", 0),
    ("linear svm", "linear_svm", 0),
]
DIM_LIGHTING = {"ambient_gain": [0.3, 0.55], "lamp_gain": [0.0, 0.0]}
TINT_SD = 3.0  # RGB units
FRESH_SEEDS = [60, 61, 62, 63, 64, 65]  # development seeds no colour sample comes from


def dim_samples(config: dict, seeds=None):
    """The held-out worlds (or `seeds`) rendered under darker light than training saw."""
    dim = copy.deepcopy(config)
    dim["generation"]["lighting"].update(DIM_LIGHTING)
    dim["generation"]["seed"] = int(config["generation"]["seed"]) + 1
    seeds = config["generation"]["heldout_world_seeds"] if seeds is None else seeds
    return generate_samples(seeds, dim, log=lambda _: None)


def tinted(samples):
    """The held-out samples, each mean nudged by a few RGB units per channel (sd TINT_SD): what shading,
    a background pixel at the mask's edge or a registration shift add to a rendered mean (gen_1049's
    white ring read (176, 179, 176))."""
    rng = np.random.default_rng(0)
    rgb = np.clip(samples.rgb + rng.normal(0.0, TINT_SD, samples.rgb.shape), 0.0, 255.0)
    return type(samples)(rgb, samples.labels, samples.kinds, samples.distances, samples.seeds)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fresh-seeds", type=int, nargs="*", default=FRESH_SEEDS, help="none: skip")
    args = parser.parse_args()
    config = load_config()
    train, heldout = load_samples()
    start = time.perf_counter()
    dim = dim_samples(config)
    render_s = time.perf_counter() - start
    sets = {
        "rings": heldout.select(heldout.kinds == "ring"),
        "cylinders": heldout.select(heldout.kinds == "cylinder"),
        "dim rings": dim.select(dim.kinds == "ring"),
        "dim cylinders": dim.select(dim.kinds == "cylinder"),
        "tinted": tinted(heldout),
    }
    if args.fresh_seeds:
        fresh = generate_samples(args.fresh_seeds, config, log=lambda _: None)
        sets.update(
            {
                "fresh": fresh,
                "fresh dim": dim_samples(config, args.fresh_seeds),
                "fresh tinted": tinted(fresh),
            }
        )
    rows = []
    for name, method, k in CANDIDATES:
        for space in SPACES:
            classifier = ColourClassifier(method, space, max(k, 1), train.rgb, train.labels)
            row = {"classifier": name, "method": method, "k": k, "space": space}
            for set_name, samples in sets.items():
                predicted = np.array(classifier.predict(samples.rgb))
                row[set_name] = float(np.mean(predicted == samples.labels))
            rows.append(row)
    chosen = config["classifier"]
    print(
        f"train: {len(train.rgb)} samples; held-out: "
        + ", ".join(f"{k} {len(v.rgb)}" for k, v in sets.items())
    )
    header = f"{'classifier':<16}" + "".join(f"{s + ' ' + space:>19}" for s in sets for space in SPACES)
    print(header)
    for name, _, _ in CANDIDATES:
        cells = []
        for set_name in sets:
            for space in SPACES:
                row = next(r for r in rows if r["classifier"] == name and r["space"] == space)
                cells.append(f"{row[set_name]:>19.3f}")
        print(f"{name:<16}" + "".join(cells))
    print(f"chosen (config/colour.yaml): {chosen['method']} k={chosen['k']} in {chosen['space']}")
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    RESULTS.write_text(
        json.dumps(
            {
                "train_samples": len(train.rgb),
                "heldout_samples": {k: len(v.rgb) for k, v in sets.items()},
                "dim_lighting": DIM_LIGHTING,
                "tint_sd_rgb": TINT_SD,
                "fresh_seeds": args.fresh_seeds,
                "dim_render_s": round(render_s, 1),
                "chosen": chosen,
                "rows": rows,
            },
            indent=2,
        )
    )
    print(f"wrote {RESULTS}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
