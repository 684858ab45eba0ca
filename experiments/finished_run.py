#!/usr/bin/env python3
"""Exit 0 when a model may be measured: a lone checkpoint (a shipped model), a run folder's
checkpoint (config.json beside it) whose losses.csv holds all of the config's epochs, or an
ensemble manifest (.json) whose every member is one of those. Exit 1, saying so on stderr, while
a run is still training, so that an experiment never measures a half-trained best.pt; exit 2 on
anything else (a missing file, a config or manifest that cannot be read).

    finished_run.py MODEL"""
import json
import os
import sys


def finished(checkpoint):
    folder = os.path.dirname(os.path.abspath(checkpoint))
    config = os.path.join(folder, "config.json")
    if not os.path.exists(config):
        return True
    losses = os.path.join(folder, "losses.csv")
    rows = 0
    if os.path.exists(losses):
        with open(losses) as f:
            rows = sum(1 for _ in f) - 1
    with open(config) as f:
        return rows >= json.load(f)["epochs"]


def main(model):
    members = [model]
    if model.endswith(".json"):
        with open(model) as f:
            manifest = json.load(f)
        if not isinstance(manifest, dict) or not isinstance(manifest.get("ensemble"), list):
            raise ValueError('not an ensemble manifest (no "ensemble" list)')
        members = [os.path.join(os.path.dirname(model), m) for m in manifest["ensemble"]]
    for member in members:
        if not os.path.isfile(member):
            raise OSError("no such checkpoint" if member == model else f"member {member}: no such checkpoint")
    training = [m for m in members if not finished(m)]
    for member in training:
        print(f"finished_run.py: {member}: its run is still training (skipped)", file=sys.stderr)
    return 1 if training else 0


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    try:
        sys.exit(main(sys.argv[1]))
    except (OSError, ValueError, KeyError, TypeError) as e:
        print(f"finished_run.py: {sys.argv[1]}: {e}", file=sys.stderr)
        sys.exit(2)
