"""What the experiments' scripts share: another experiment's tables.py loaded under a name of its
own (several are called tables), a bootstrap generator per table cell, and SemanticKITTI's class
names and movable classes."""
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


# SemanticKITTI class names by id.
SEMANTIC_NAMES = {0: "unlabeled", 1: "outlier", 10: "car", 11: "bicycle", 13: "bus", 15: "motorcycle", 16: "on-rails",
                  18: "truck", 20: "other-vehicle", 30: "person", 31: "bicyclist", 32: "motorcyclist", 40: "road",
                  44: "parking", 48: "sidewalk", 49: "other-ground", 50: "building", 51: "fence", 52: "other-structure",
                  60: "lane-marking", 70: "vegetation", 71: "trunk", 72: "terrain", 80: "pole", 81: "traffic-sign",
                  99: "other-object", 252: "moving-car", 253: "moving-bicyclist", 254: "moving-person",
                  255: "moving-motorcyclist", 256: "moving-on-rails", 257: "moving-bus", 258: "moving-truck",
                  259: "moving-other-vehicle"}
BUILDING = 50  # SemanticKITTI's building class
# The movable classes, parked or moving (data/semantic_kitti.cpp): the mask's dynamic class.
MOVABLE = {10, 11, 13, 15, 16, 18, 20, 30, 31, 32, *range(252, 260)}
