"""The phases of a benchmark run: prepare inputs and sources, build every driver (two at a
time), check the comparisons against us, time (one thing at a time), count instructions
(two at a time) and measure the generator; then gather everything into one results dict."""

from __future__ import annotations

import argparse
import functools
import math
import sys
import time
from collections.abc import Callable
from concurrent.futures import Future, ThreadPoolExecutor
from pathlib import Path
from typing import Any

from bench import compare, generation, manifest, ours, pinocchio_bench
from bench.build import BuildError, Target, build
from bench.config import FLAG_SETS, REPO, Settings
from bench.driver import Timing
from bench.pinocchio_bench import Agreement

_START = time.perf_counter()


def _log(message: str) -> None:
    """A progress line on stderr with the seconds since the start (stdout has the tables)."""
    print(f"bench [{time.perf_counter() - _START:4.0f} s]: {message}", file=sys.stderr, flush=True)


def _finite(value: float | None) -> float | None:
    """None for a missing or non-finite figure, so the JSON stays valid."""
    return value if value is not None and math.isfinite(value) else None


def _ratio(theirs: float | None, ours_value: float | None) -> float | None:
    """theirs / ours, None when either is missing."""
    if theirs is None or not ours_value:
        return None
    return theirs / ours_value


class Run:
    """One benchmark run over the selected robots and functions."""

    def __init__(
        self,
        settings: Settings,
        generated: Path,
        out: Path,
        selection: dict[str, list[manifest.Function]],
        args: argparse.Namespace,
    ) -> None:
        """Remember what to measure; nothing is done yet."""
        self.settings = settings
        self.generated = generated
        self.out = out
        self.selection = selection
        self.args = args
        self.build_dir = out / "build"
        self.works: dict[str, ours.RobotWork] = {}
        self.casadi: compare.CasadiWork | None = None
        self.pinocchio: compare.PinocchioWork | None = None
        self.notes: list[str] = []
        self.robot_notes: dict[str, list[str]] = {robot: [] for robot in selection}
        self._casadi_target: Target | None = None
        self._pin_targets: list[tuple[str, Target]] = []

    @property
    def compared(self) -> str | None:
        """The robot compared with Pinocchio and CasADi, if it is selected."""
        return self.args.compare if self.args.compare in self.selection else None

    def prepare(self) -> None:
        """Input pools, driver glue, CasADi's generated C and the Pinocchio model file."""
        for robot, functions in self.selection.items():
            _log(f"{robot}: {len(functions)} functions, drawing {self.settings.pool} inputs")
            work_dir = self.out / "work" / robot
            self.works[robot] = ours.prepare(
                robot, functions, self.generated, work_dir, self.settings
            )
        compared = self.compared
        if compared is None:
            return
        work = self.works[compared]
        if not self.args.no_casadi:
            _log(f"{compared}: CasADi code generation")
            self.casadi, self._casadi_target = compare.prepare_casadi(work, self.generated)
        if not self.args.no_pinocchio:
            self._prepare_pinocchio(work)

    def _prepare_pinocchio(self, work: ours.RobotWork) -> None:
        """The Pinocchio model and targets, or a note saying why there are none."""
        installation = pinocchio_bench.locate()
        source = manifest.robot_source(self.generated / "manifest.json", work.robot)
        if installation is None:
            self.robot_notes[work.robot].append(
                "Pinocchio not installed (pip install -e '.[bench]'): no comparison"
            )
        elif source is None or not (REPO / source).is_file():
            self.robot_notes[work.robot].append("robot file not found: no Pinocchio comparison")
        elif not any(name in pinocchio_bench.ALGORITHMS for name in work.names):
            return
        else:
            self.pinocchio, self._pin_targets = compare.prepare_pinocchio(
                work, REPO / source, installation
            )
            self.robot_notes[work.robot].append(
                f"Pinocchio {installation.version}, header-only with Eigen from "
                f"{installation.eigen} (the pin wheel ships no Eigen headers), -DNDEBUG"
            )

    def build(self) -> None:
        """Build every driver, two compilers at a time (Pinocchio's, the slowest, first)."""
        start = time.perf_counter()
        jobs: list[tuple[str, str, Future[Path]]] = []
        with ThreadPoolExecutor(max_workers=2) as pool:
            for slug, target in self._pin_targets:
                jobs.append(("pinocchio", slug, pool.submit(build, target, self.build_dir)))
            for robot, work in self.works.items():
                for slug, target in ours.targets(work, self.generated):
                    jobs.append((robot, slug, pool.submit(build, target, self.build_dir)))
            if self.compared is not None:
                hooked = ours.hooked_target(self.works[self.compared], self.generated)
                jobs.append(("hooked", self.compared, pool.submit(build, hooked, self.build_dir)))
            if self._casadi_target is not None:
                future = pool.submit(build, self._casadi_target, self.build_dir)
                jobs.append(("casadi", "O2", future))
            _log(f"building {len(jobs)} drivers (Pinocchio takes a few minutes the first time)")
            for owner, slug, future in jobs:
                self._collect(owner, slug, future)
        _log(f"built in {time.perf_counter() - start:.0f} s")

    def _collect(self, owner: str, slug: str, future: Future[Path]) -> None:
        """Store one built binary; a failed Pinocchio build only drops the comparison."""
        try:
            binary = future.result()
        except BuildError as error:
            if owner != "pinocchio":
                raise
            if self.pinocchio is not None and self.compared is not None:
                self.robot_notes[self.compared].append(f"Pinocchio build failed: {error}")
            self.pinocchio = None
            return
        if owner == "pinocchio":
            if self.pinocchio is not None:
                self.pinocchio.binaries[slug] = binary
        elif owner == "casadi":
            if self.casadi is not None:
                self.casadi.binary = binary
        elif owner == "hooked":
            self.works[slug].hooked = binary
        else:
            self.works[owner].binaries[slug] = binary

    def measure(self, info: dict[str, Any]) -> dict[str, Any]:
        """Checks, timings, instruction counts and generation; the results dict."""
        pin_agree, casadi_agree = self._checks()
        _log("timing the C (one function at a time)")
        c_times = {robot: ours.time_c(work, self.settings) for robot, work in self.works.items()}
        casadi_times: dict[str, Timing] = {}
        if self.casadi is not None and self.compared is not None:
            names = self.works[self.compared].names
            casadi_times = compare.time_casadi(self.casadi, names, self.settings)
        agreed = [name for name, a in pin_agree.items() if a.ok]
        pin_times: dict[str, dict[str, Timing]] = {}
        if self.pinocchio is not None and self.compared is not None and agreed:
            work = self.works[self.compared]
            pin_times = compare.time_pinocchio(work, self.pinocchio, agreed, self.settings)
        numpy_times = {}
        if not self.args.no_numpy:
            _log("timing numpy")
            numpy_times = {r: ours.time_numpy(w, self.settings) for r, w in self.works.items()}
        counts = self._counts(agreed)
        generations = self._generations()
        robots = {
            robot: self._robot_entry(
                robot, c_times[robot], numpy_times.get(robot, {}), counts, generations
            )
            for robot in self.works
        }
        if self.compared is not None:
            entry = robots[self.compared]
            for name, count in counts.get("poly-sincos", {}).items():
                entry["functions"][name]["instructions_poly_sincos"] = count
            self._add_casadi(entry, casadi_agree, casadi_times, counts.get("casadi", {}))
            self._add_pinocchio(entry, pin_agree, pin_times, counts.get("pinocchio", {}))
        return {
            "machine": info,
            "settings": self._settings(),
            "robots": robots,
            "notes": self.notes,
        }

    def _checks(self) -> tuple[dict[str, Agreement], dict[str, Agreement]]:
        """Pinocchio's and CasADi's results against ours, before anything is timed."""
        pin: dict[str, Agreement] = {}
        cas: dict[str, Agreement] = {}
        if self.compared is None:
            return pin, cas
        work = self.works[self.compared]
        if self.pinocchio is not None and self.pinocchio.binaries:
            pin = compare.check_pinocchio(work, self.pinocchio, self.settings)
            for name, a in pin.items():
                verdict = "agrees" if a.ok else "DISAGREES beyond 1e-9: not compared"
                _log(
                    f"Pinocchio {pinocchio_bench.ALGORITHMS[name]} vs {name}: max abs diff "
                    f"{a.max_abs:.2e}, max rel diff {a.max_rel:.2e}: {verdict}"
                )
        if self.casadi is not None and self.casadi.binary is not None:
            cas = compare.check_casadi(work, self.casadi, self.settings)
            worst = max(cas.items(), key=lambda item: item[1].max_rel)
            _log(f"CasADi codegen vs ours: largest rel diff {worst[1].max_rel:.1e} ({worst[0]})")
        return pin, cas

    def _counts(self, agreed: list[str]) -> dict[str, dict[str, float]]:
        """Instructions per call ('ours:<robot>', 'poly-sincos' for the compared robot with
        examples/c/poly_sincos.c on the hook, 'casadi', 'pinocchio'), two runs at a time."""
        if self.args.no_callgrind:
            return {}
        _log("counting instructions under callgrind")
        jobs: dict[str, Callable[[], dict[str, float]]] = {}
        for robot, work in self.works.items():
            jobs[f"ours:{robot}"] = functools.partial(ours.count_c, work, self.settings)
        if self.compared is not None:
            work = self.works[self.compared]
            jobs["poly-sincos"] = functools.partial(ours.count_hooked, work, self.settings)
            casadi = self.casadi
            if casadi is not None and casadi.binary is not None:
                jobs["casadi"] = lambda: compare.count_casadi(casadi, work.names, self.settings)
            pin = self.pinocchio
            if pin is not None and agreed:
                jobs["pinocchio"] = lambda: compare.count_pinocchio(
                    work, pin, agreed, self.settings
                )
        with ThreadPoolExecutor(max_workers=2) as pool:
            futures = {key: pool.submit(job) for key, job in jobs.items()}
            return {key: future.result() for key, future in futures.items()}

    def _generations(self) -> dict[str, generation.Generation]:
        """Generator wall time and peak RSS per robot (one after the other)."""
        if self.args.no_generation:
            return {}
        result = {}
        for robot in self.works:
            source = manifest.robot_source(self.generated / "manifest.json", robot)
            if source is None or not (REPO / source).is_file():
                self.robot_notes[robot].append("robot file not found: generation not measured")
                continue
            _log(f"{robot}: timing the generator on {source}")
            result[robot] = generation.measure(REPO / source, REPO)
        return result

    def _robot_entry(
        self,
        robot: str,
        c_times: dict[str, dict[str, Timing]],
        numpy_times: dict[str, Any],
        counts: dict[str, dict[str, float]],
        generations: dict[str, generation.Generation],
    ) -> dict[str, Any]:
        """The results of one robot's own functions."""
        instructions = counts.get(f"ours:{robot}", {})
        functions = {}
        for f in self.works[robot].functions:
            nt = numpy_times.get(f.name)
            functions[f.name] = {
                "ops": f.ops,
                "c_ns": {slug: c_times[slug][f.name].median_ns for slug in c_times},
                "c_min_ns": {slug: c_times[slug][f.name].min_ns for slug in c_times},
                "instructions": instructions.get(f.name),
                "numpy_single_us": nt.single_us if nt else None,
                "numpy_batch_ns_per_sample": nt.batch_ns_per_sample if nt else None,
            }
        g = generations.get(robot)
        return {
            "flag_labels": {slug: flags.label for slug, flags in FLAG_SETS},
            "functions": functions,
            "generation": {"wall_s": g.wall_s, "peak_rss_mib": g.peak_rss_mib} if g else None,
            "pinocchio": None,
            "notes": self.robot_notes[robot],
        }

    def _add_casadi(
        self,
        entry: dict[str, Any],
        agree: dict[str, Agreement],
        times: dict[str, Timing],
        counts: dict[str, float],
    ) -> None:
        """CasADi's generated C next to each of our functions, with ratios to ours (-O2)."""
        for name, f in entry["functions"].items():
            if name not in times:
                continue
            ns, count = times[name].median_ns, counts.get(name)
            f["casadi"] = {
                "ns": ns,
                "min_ns": times[name].min_ns,
                "instructions": count,
                "max_rel_diff": _finite(agree[name].max_rel) if name in agree else None,
                "ratio_ns": _ratio(ns, f["c_ns"].get(FLAG_SETS[0][0])),
                "ratio_instructions": _ratio(count, f["instructions"]),
            }

    def _add_pinocchio(
        self,
        entry: dict[str, Any],
        agree: dict[str, Agreement],
        times: dict[str, dict[str, Timing]],
        counts: dict[str, float],
    ) -> None:
        """Pinocchio next to the functions it computes too, with ratios to ours."""
        if self.pinocchio is None or not agree:
            return
        rows = {}
        for name, a in agree.items():
            ours_f = entry["functions"][name]
            ns = {slug: t[name].median_ns for slug, t in times.items() if name in t}
            rows[name] = {
                "algorithm": pinocchio_bench.ALGORITHMS[name],
                "max_abs_diff": _finite(a.max_abs),
                "max_rel_diff": _finite(a.max_rel),
                "agrees": a.ok,
                "ns": ns,
                "ratio_ns": {s: _ratio(v, ours_f["c_ns"].get(s)) for s, v in ns.items()},
                "instructions": counts.get(name),
                "ratio_instructions": _ratio(counts.get(name), ours_f["instructions"]),
                "ratio_instructions_poly_sincos": _ratio(
                    counts.get(name), ours_f.get("instructions_poly_sincos")
                ),
            }
        entry["pinocchio"] = {"version": self.pinocchio.installation.version, "rows": rows}

    def _settings(self) -> dict[str, Any]:
        """The settings, for the report."""
        s = self.settings
        return {
            "quick": bool(self.args.quick),
            "pool": s.pool,
            "reps": s.reps,
            "target_ms": s.target_ns / 1e6,
            "numpy_reps": s.numpy_reps,
            "numpy_batch": s.numpy_batch,
            "callgrind_short": s.callgrind.short,
            "callgrind_long": s.callgrind.long,
            "callgrind_pool": s.callgrind.pool,
            "check_samples": s.check_samples,
        }
