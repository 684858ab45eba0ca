"""What the experiments' tables.py scripts share: another experiment's tables.py loaded under a
name of its own (several are called tables), and a bootstrap generator per table cell."""
import importlib.util
import random
from pathlib import Path

HERE = Path(__file__).resolve().parent


def load_tables(experiment):
    """experiments/EXPERIMENT/tables.py as the module EXPERIMENT_tables."""
    spec = importlib.util.spec_from_file_location(f"{experiment}_tables", HERE / experiment / "tables.py")
    loaded = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(loaded)
    return loaded


def cell_rng(*key):
    """The bootstrap's generator for one table cell, seeded by the cell's names: a cell's interval
    stays the same when models or rows are added."""
    return random.Random("/".join(key))
