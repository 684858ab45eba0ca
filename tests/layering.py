#!/usr/bin/env python3
"""The layering, from the CMake graph: every module under src/ is a glidr_library, and a module's
sources include only its own headers and those of the modules it links, directly or through
others (its declared dependencies, one way); Torch is included only by model, train, augment and
eval; nothing that ships includes a test oracle. Fails naming the file and the include.

    layering.py SOURCE_DIR MODULE_GRAPH [UNBUILT,...]

MODULE_GRAPH has a line "name folder: dep dep ..." per library (cmake/GlidrTargets.cmake); the
modules under src/ are checked, the others (the benchmarks') are part of the graph. UNBUILT names
the src/ folders this configuration leaves out (without Torch), which must still exist."""
import re
import sys
from pathlib import Path

TORCH_MODULES = {"model", "train", "augment", "eval"}
INCLUDE = re.compile(r'^\s*#\s*include\s+[<"]([^>"]+)[>"]', re.M)


def closure(graph, name, seen=None):
    seen = set() if seen is None else seen
    for dep in graph.get(name, ()):
        if dep not in seen:
            seen.add(dep)
            closure(graph, dep, seen)
    return seen


def main(source_dir, graph_file, unbuilt=""):
    root = Path(source_dir)
    problems = []
    graph, checked = {}, set()
    for line in Path(graph_file).read_text().splitlines():
        if line.strip():
            head, _, deps = line.partition(":")
            name, folder = head.split()
            graph[name] = deps.split()
            if folder == f"src/{name}":
                checked.add(name)
            elif folder.startswith("src/"):
                problems.append(f"{graph_file}: glidr_{name} is defined in {folder}, not src/{name}")
    unbuilt = {u for u in unbuilt.split(",") if u}
    folders = {p.name for p in (root / "src").iterdir() if p.is_dir()}
    for name in sorted(checked | unbuilt):
        if name not in folders or not any((root / "src" / name).glob("*.[ch]pp")):
            problems.append(f"src/{name}: the module's folder is missing or has no sources")
    for folder in sorted(folders - checked - unbuilt):
        problems.append(f"src/{folder}: a folder that is no glidr_library")
    if len(checked) < 8:
        problems.append(f"{graph_file}: only {len(checked)} modules under src/ in the graph")
    for name in sorted(checked):
        allowed = {name} | closure(graph, name)
        for path in sorted((root / "src" / name).glob("*.[ch]pp")):
            for header in INCLUDE.findall(path.read_text()):
                module = header.split("/")[0] if "/" in header else None
                where = f"{path.relative_to(root)}: #include {header}"
                if module in folders and module not in allowed:
                    problems.append(f"{where}: {name} does not link glidr_{module}")
                if header.startswith("torch/") and name not in TORCH_MODULES:
                    problems.append(f"{where}: Torch outside {', '.join(sorted(TORCH_MODULES))}")
    for shipped in ("src", "apps", "bench/figures", "python/src"):
        for path in sorted((root / shipped).rglob("*.[ch]pp")):
            for header in INCLUDE.findall(path.read_text()):
                if header.startswith(("oracles", "test_util")):
                    problems.append(f"{path.relative_to(root)}: #include {header}: a test oracle in shipped code")
    for problem in problems:
        print(problem)
    print(f"layering: {len(checked)} modules under src/, {len(problems)} problems")
    return 1 if problems else 0


if __name__ == "__main__":
    if len(sys.argv) not in (3, 4):
        sys.exit(__doc__)
    sys.exit(main(*sys.argv[1:]))
