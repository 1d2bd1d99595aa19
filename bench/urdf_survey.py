"""Every URDF of the installed example-robot-data package, read as a new user would
(`dhgen generate FILE`, no options): what the loader makes of it (its joints, a chain or a
tree, the numbers snapped, the warnings) or the one line it refuses it with; and, for the
files it accepts with at most GENERATE_JOINTS joints, the generation's wall time and peak
memory with every function, one file at a time."""

from __future__ import annotations

import dataclasses
import sysconfig
from dataclasses import dataclass
from pathlib import Path

from bench.generation import measure
from derive.errors import RobotFileError
from derive.model.urdf import load_urdf

# a tree of more joints (a quadruped's 12 and up) takes minutes and is left to --robots runs
GENERATE_JOINTS = 9


def package_root() -> Path | None:
    """Where the package's robots are installed (pip's cmeel prefix), or None."""
    root = Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix/share/example-robot-data"
    return root / "robots" if root.is_dir() else None


@dataclass(frozen=True)
class Entry:
    """One file: the loader's model (joints, tree, snaps, warnings) or its refusal, and the
    generation figures when it was generated."""

    file: str
    joints: int = 0
    tree: bool = False
    snaps: int = 0
    warnings: int = 0
    refused: str = ""
    wall_s: float | None = None
    peak_rss_mib: float | None = None
    failed: str = ""


def survey(root: Path, repo: Path, generate: bool) -> list[Entry]:
    """Each URDF under `root`, in path order."""
    entries = []
    for path in sorted(root.rglob("*.urdf")):
        name = str(path.relative_to(root))
        try:
            robot = load_urdf(path)
        except RobotFileError as error:
            # the line without the install path, which is the same for every file
            entries.append(Entry(name, refused=str(error).replace(str(path), "FILE")))
            continue
        assert robot.urdf is not None
        warnings = len(robot.urdf.notes) + len(robot.urdf.mimics)
        entry = Entry(
            name,
            robot.n,
            robot.urdf.tree,
            len(robot.snapped.snaps) if robot.snapped else 0,
            warnings,
        )
        if generate and robot.n <= GENERATE_JOINTS:
            try:
                figures = measure(path, repo)
                entry = dataclasses.replace(
                    entry, wall_s=figures.wall_s, peak_rss_mib=figures.peak_rss_mib
                )
            except RuntimeError as error:
                entry = dataclasses.replace(entry, failed=str(error).splitlines()[-1])
        entries.append(entry)
    return entries


def results(repo: Path, generate: bool) -> dict[str, object] | None:
    """The survey as a JSON-ready dict, None without the package."""
    root = package_root()
    if root is None:
        return None
    entries = survey(root, repo, generate)
    return {
        "generated_up_to_joints": GENERATE_JOINTS if generate else 0,
        "entries": [e.__dict__ for e in entries],
    }
