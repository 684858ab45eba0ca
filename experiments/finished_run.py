#!/usr/bin/env python3
"""Exit 0 when a checkpoint may be measured: a lone file (a shipped model), or a run folder
(config.json beside it) whose losses.csv holds all of the config's epochs; exit 1 while the run is
still training, so that an experiment never measures a half-trained best.pt.

    finished_run.py CHECKPOINT"""
import json
import os
import sys

if len(sys.argv) != 2:
    sys.exit(__doc__)
folder = os.path.dirname(os.path.abspath(sys.argv[1]))
config = os.path.join(folder, "config.json")
if os.path.exists(config):
    losses = os.path.join(folder, "losses.csv")
    rows = sum(1 for _ in open(losses)) - 1 if os.path.exists(losses) else 0
    sys.exit(rows < json.load(open(config))["epochs"])
