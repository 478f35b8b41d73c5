"""Full-scale benchmark (docs/cluster.md, sizing): one camera-scale test through every stage, in-process.

``vppdic bench fullscale [--frames 135 270 540]`` (or ``python -m vppdic.bench.fullscale``)
renders the ``fullscale-S50-91kPa`` scene once, then for each frame count N runs ingest, DIC,
strain, profiles, stiffness and models on the first N frames (a raw-layout folder whose manifest
lists N images, linked to the rendered ones) and prints, per stage: wall time, frames per second
and the peak resident memory of the process that ran it. Each stage runs in a fresh (spawned)
Python process, so its peak memory is its own and one stage's caches do not help the next; the
time is measured inside that process around the stage call only (imports excluded).

A linear fit t = a + b N per stage shows whether time is linear in frames, and gives the
projection for a campaign (96 tests x 540 frames): on one 2-core machine, and on N cluster
nodes taken to be like the measuring one (one test per node at a time; ``dic.frames_per_chunk``
spreads one test's DIC over several nodes when nodes outnumber tests).

After the stages the naive matcher of ``vppdic.bench dic_speed`` is timed on a few frames of
the largest run (``--reference-frames``, one thread, the DIC result's point grid) and the DIC
stage's time is printed as a multiple of it: a whole-stage wall time moves with the speed of
the shared machine, that ratio much less.

A stage whose module or function does not exist yet is reported as missing, never faked.
"""
from __future__ import annotations

import argparse
import importlib
import inspect
import json
import logging
import math
import multiprocessing as mp
import os
import platform
import resource
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from vppdic import kernel_cache, resources
from vppdic.bench.folders import subset_folder
from vppdic.bench.naive_reference import machine_reference
from vppdic.io.config_file import read_config_file

log = logging.getLogger(__name__)

SCENE = "fullscale-S50-91kPa"
CAMPAIGN_TESTS = 96          # 3 skins x 4 vacuum levels x 8 repeats (a full campaign)
CAMPAIGN_FRAMES = 540        # frames per test of the lab campaign
CLUSTER_NODES = (4, 16)
JOB_START_S = 0.6            # measured cost of one script job's imports (docs/design.md §5)


@dataclass(frozen=True)
class Stage:
    """One pipeline stage: where its function lives and what file it writes."""

    name: str
    module: str
    function: str
    output: str              #: key under which its result path is known to later stages
    section: str | None      #: config section passed as ``config``
    per_frame: bool = True   #: cost grows with frames (False: model curves, fits)


STAGES = (
    Stage("ingest", "vppdic.stages.ingest", "ingest_test", "ingest_nc", "ingest"),
    Stage("dic", "vppdic.stages.dic", "run_dic", "dic_nc", "dic"),
    Stage("strain", "vppdic.stages.strain", "run_strain", "strain_nc", "strain"),
    Stage("profiles", "vppdic.stages.strain", "run_profiles", "profiles_nc", "strain"),
    Stage("stiffness", "vppdic.stages.stiffness", "run_stiffness", "stiffness_nc", "stiffness",
          per_frame=False),
    Stage("models", "vppdic.stages.models", "run_models", "models_nc", "models", per_frame=False),
)
SYNTH = Stage("synth", "vppdic.stages.synth", "render_scene", "test_dir", "synth")

# Names a stage function may use for an input, mapped to the key of the value we hold.
ALIASES = {
    "test_dir": "test_dir", "test_folder": "test_dir", "folder": "test_dir",
    "ingest_nc": "ingest_nc", "ingest": "ingest_nc", "ingest_file": "ingest_nc",
    "dic_nc": "dic_nc", "dic": "dic_nc", "dic_file": "dic_nc",
    "strain_nc": "strain_nc", "strain": "strain_nc",
    "profiles_nc": "profiles_nc", "profile_nc": "profiles_nc", "profiles": "profiles_nc",
    "stiffness_nc": "stiffness_nc", "stiffness": "stiffness_nc",
    "scene": "scene_path", "scene_path": "scene_path", "scene_yaml": "scene_path",
    "scene_file": "scene_path",
    "out_dir": "out", "output_dir": "out", "out_folder": "out",
    "out_nc": "out", "out": "out", "output": "out", "out_path": "out",
    "threads": "threads", "n_threads": "threads",
    "config": "config",
}


@dataclass
class Result:
    stage: str
    frames: int
    status: str                              #: ok | missing | failed
    seconds: float = math.nan
    peak_rss_mb: float = math.nan
    message: str = ""
    extra: dict[str, Any] = field(default_factory=dict)


def bind_arguments(func, values: dict[str, Any]) -> tuple[dict[str, Any], list[str]]:
    """Keyword arguments for ``func`` from ``values`` (via ALIASES); also the unmet names."""
    kwargs, unmet = {}, []
    for name, p in inspect.signature(func).parameters.items():
        if p.kind in (p.VAR_POSITIONAL, p.VAR_KEYWORD):
            continue
        key = ALIASES.get(name)
        if key is not None and key in values:
            kwargs[name] = values[key]
        elif p.default is p.empty:
            unmet.append(name)
    return kwargs, unmet


def lookup(stage: Stage):
    """The stage function, or None and why it is missing."""
    try:
        module = importlib.import_module(stage.module)
    except ModuleNotFoundError as exc:
        if exc.name and stage.module.startswith(exc.name):
            return None, f"module {stage.module} does not exist yet"
        raise
    func = getattr(module, stage.function, None)
    if func is None:
        return None, f"{stage.module}.{stage.function} does not exist yet"
    return func, ""


def _worker(stage: Stage, values: dict[str, Any], config: dict[str, Any], conn) -> None:
    """Run one stage in this (spawned) process and send back time and peak memory."""
    logging.basicConfig(level=logging.WARNING)
    try:
        from vppdic.config import load_sections

        func, why = lookup(stage)
        if func is None:
            conn.send(("missing", math.nan, math.nan, why, {}))
            return
        values = dict(values)
        if stage.section is not None:
            sections = load_sections({k: v for k, v in config.items() if k != "synth"})
            if stage.section in sections:
                values["config"] = sections[stage.section]
        kwargs, unmet = bind_arguments(func, values)
        if unmet:
            producers = {s.output: s.name for s in STAGES}
            waits = sorted({producers[ALIASES[n]] for n in unmet if ALIASES.get(n) in producers})
            why = (f"needs the output of {', '.join(waits)}, which did not run" if waits else
                   f"{stage.function} needs {unmet}, which the benchmark cannot supply")
            conn.send(("missing", math.nan, math.nan, why, {}))
            return
        t0 = time.perf_counter()
        func(**kwargs)
        seconds = time.perf_counter() - t0
        peak_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
        conn.send(("ok", seconds, peak_mb, "", kernel_cache.compile_counts()))
    except Exception as exc:  # noqa: BLE001 - reported, the benchmark goes on
        conn.send(("failed", math.nan, math.nan, f"{type(exc).__name__}: {exc}", {}))
    finally:
        conn.close()


def run_stage(stage: Stage, values: dict[str, Any], config: dict[str, Any],
              frames: int) -> Result:
    load_before = os.getloadavg()[0]
    ctx = mp.get_context("spawn")
    parent, child = ctx.Pipe(duplex=False)
    proc = ctx.Process(target=_worker, args=(stage, values, config, child))
    proc.start()
    child.close()
    try:
        status, seconds, peak, message, kernels = parent.recv()
    except EOFError:
        status, seconds, peak, message, kernels = "failed", math.nan, math.nan, "worker died", {}
    proc.join()
    if proc.exitcode not in (0, None) and status == "ok":
        status, message = "failed", f"worker exit code {proc.exitcode}"
    extra = {"load_avg_1min_before": load_before, "load_avg_1min_after": os.getloadavg()[0],
             **kernels}
    return Result(stage.name, frames, status, seconds, peak, message, extra=extra)


def linear_fit(frames: list[int], seconds: list[float]) -> tuple[float, float]:
    """Least-squares t = a + b n; with one point, b = t / n and a = 0."""
    n, t = np.asarray(frames, float), np.asarray(seconds, float)
    if len(n) < 2:
        return 0.0, float(t[0] / n[0])
    b, a = np.polyfit(n, t, 1)
    return float(a), float(b)


def time_at_campaign_frames(ok: list[Result]) -> float:
    """Stage time of a CAMPAIGN_FRAMES test: measured if run, else scaled from the largest run
    (t x 540 / N, which keeps any fixed cost, so it errs on the slow side)."""
    exact = [r.seconds for r in ok if r.frames == CAMPAIGN_FRAMES]
    if exact:
        return float(np.median(exact))
    big = max(ok, key=lambda r: r.frames)
    return big.seconds * CAMPAIGN_FRAMES / big.frames


def projection(per_test_s: float, dic_s: float, stages_per_test: int) -> dict[str, float]:
    """Campaign wall time [h] on the measuring machine and on cluster nodes like it."""
    overhead = stages_per_test * JOB_START_S
    one = per_test_s + overhead
    out = {"machine_2core_h": CAMPAIGN_TESTS * one / 3600.0}
    for nodes in CLUSTER_NODES:
        out[f"nodes_{nodes}_h"] = math.ceil(CAMPAIGN_TESTS / nodes) * one / 3600.0
    out["dic_share"] = dic_s / per_test_s if per_test_s > 0 else math.nan
    return out


def machine() -> str:
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    mem = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") / 2**30
    return f"{cpu}, {os.cpu_count()} cores, {mem:.0f} GiB, Python {platform.python_version()}"


def truncated_scene(scene_path: Path, out_root: Path, n_frames: int) -> Path:
    """The scene itself, or a copy under ``out_root`` that renders only its first frames."""
    spec = yaml.safe_load(scene_path.read_text())
    total = int(spec["camera"]["n_frames"])
    if n_frames >= total:
        return scene_path
    spec["camera"]["n_frames"] = int(n_frames)
    dest = out_root / "scenes" / f"{scene_path.stem}-first{n_frames}.yaml"
    dest.parent.mkdir(parents=True, exist_ok=True)
    dest.write_text(f"# first {n_frames} of {total} frames of {scene_path}\n"
                    + yaml.safe_dump(spec, sort_keys=False))
    return dest


def render(scene_path: Path, out_root: Path, config: dict[str, Any], threads: int,
           reuse: bool) -> tuple[Path | None, Result]:
    dest = out_root / "synthetic" / scene_path.stem
    if reuse and (dest / "manifest.yaml").is_file():
        return dest, Result("synth", 0, "reused", message=str(dest))
    values = {"scene_path": str(scene_path), "out": str(dest), "threads": threads,
              "test_dir": str(dest)}
    n_frames = int(yaml.safe_load(scene_path.read_text())["camera"]["n_frames"])
    res = run_stage(SYNTH, values, config, n_frames)
    if res.status == "ok" and not (dest / "manifest.yaml").is_file():
        res.status, res.message = "failed", f"render_scene wrote no {dest}/manifest.yaml"
    return (dest if res.status == "ok" else None), res


def run_subset(full: Path, out_root: Path, n_frames: int, config: dict[str, Any],
               threads: int) -> list[Result]:
    test = subset_folder(full, out_root / "tests" / f"f{n_frames}", n_frames)
    values: dict[str, Any] = {"test_dir": str(test), "threads": threads}
    results = []
    for stage in STAGES:
        values[stage.output] = str(out_root / stage.name / f"f{n_frames}.nc")
        Path(values[stage.output]).parent.mkdir(parents=True, exist_ok=True)
        res = run_stage(stage, {**values, "out": values[stage.output]}, config, n_frames)
        results.append(res)
        log.info("%s f%d: %s %.1f s", stage.name, n_frames, res.status, res.seconds)
        print(f"  {stage.name:<10} {n_frames:>5} frames  {_fmt(res)}", flush=True)
        if res.status != "ok":
            values.pop(stage.output)  # later stages that need it report it unmet
    return results


def _fmt(res: Result) -> str:
    if res.status != "ok":
        return f"{res.status}: {res.message}"
    per_frame = next((s.per_frame for s in (*STAGES, SYNTH) if s.name == res.stage), False)
    fps = (f"{res.frames / res.seconds:7.2f} frames/s" if per_frame and res.seconds > 0
           else " " * 16)
    load = res.extra.get("load_avg_1min_before"), res.extra.get("load_avg_1min_after")
    at = f"  load {load[0]:.1f}-{load[1]:.1f}" if None not in load else ""
    n = res.extra.get("kernels_compiled", 0)
    compiled = f"  compile included ({n} kernels)" if n else ""
    return f"{res.seconds:8.2f} s  {fps}  peak {res.peak_rss_mb:7.0f} MB{at}{compiled}"


def summarise(results: list[Result], frames: list[int]) -> dict[str, Any]:
    lines, fits = [], {}
    per_test, dic_s, n_ok = 0.0, 0.0, 0
    for stage in STAGES:
        ok = [r for r in results if r.stage == stage.name and r.status == "ok"]
        # a run that compiled kernels measures numba: left out when a cached run exists
        ok = [r for r in ok if not r.extra.get("kernels_compiled")] or ok
        if not ok:
            why = next((r.message for r in results if r.stage == stage.name), "not run")
            lines.append(f"  {stage.name:<10} MISSING ({why})")
            continue
        a, b = linear_fit([r.frames for r in ok], [r.seconds for r in ok])
        t_full = time_at_campaign_frames(ok) if stage.per_frame else float(
            np.mean([r.seconds for r in ok]))
        per_s = [r.seconds / r.frames for r in ok]
        fits[stage.name] = {"a_s": a, "b_s_per_frame": b, "t_540_s": t_full,
                            "s_per_frame": per_s, "peak_rss_mb": max(r.peak_rss_mb for r in ok)}
        spread = (max(per_s) / min(per_s)) if min(per_s) > 0 else math.nan
        lines.append(f"  {stage.name:<10} fit t = {a:6.2f} s + {b:7.4f} s/frame x N; "
                     f"{t_full:7.1f} s at {CAMPAIGN_FRAMES} frames; s/frame max/min over N = "
                     f"{spread:4.2f}; peak {fits[stage.name]['peak_rss_mb']:.0f} MB")
        per_test += t_full
        n_ok += 1
        if stage.name == "dic":
            dic_s = t_full
    proj = projection(per_test, dic_s, n_ok) if n_ok else {}
    return {"lines": lines, "fits": fits, "per_test_540_s": per_test, "projection": proj,
            "stages_measured": n_ok, "frames": frames}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--frames", type=int, nargs="+", default=[135, 270, 540],
                    help="frame counts to run (first N frames of the scene) [frames]")
    ap.add_argument("--scene", default=str(resources.scene_path(SCENE)), help="scene YAML")
    ap.add_argument("--config", default=None,
                    help="workflow config [workflow/config/config.yaml if it exists here, else "
                         "the built-in defaults]")
    ap.add_argument("--out", default="results/bench/fullscale", help="output folder")
    ap.add_argument("--threads", type=int, default=min(2, os.cpu_count() or 1),
                    help="threads for DIC and rendering [CPUs]")
    ap.add_argument("--reuse-render", action="store_true",
                    help="reuse a scene already rendered under OUT/synthetic/")
    ap.add_argument("--render-frames", type=int, default=None,
                    help="render only the first N frames of the scene (a beam scene's frames "
                         "depend on their time only, so they equal the full render's first N); "
                         "default: all, or max(--frames)+1 when that is fewer")
    ap.add_argument("--test-dir", default=None,
                    help="process this raw-layout test folder (e.g. a lab test) instead of "
                         "rendering the scene")
    ap.add_argument("--reference-frames", type=int, default=6,
                    help="frames of the largest run on which the naive matcher is timed after "
                         "the stages, as the machine-speed baseline of the DIC stage (0: none)")
    args = ap.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")
    if any(n < 1 for n in args.frames):
        raise ValueError("--frames: give positive frame counts, e.g. --frames 135 270 540")
    out_root = Path(args.out)
    out_root.mkdir(parents=True, exist_ok=True)
    config = read_config_file(args.config)  # the workflow config the stages run with
    print(f"fullscale benchmark on {machine()}")
    scene = Path(args.scene)
    if args.test_dir:
        full = Path(args.test_dir)
        res = Result("synth", 0, "reused", message=f"given test folder {full}")
        if not (full / "manifest.yaml").is_file():
            raise ValueError(f"--test-dir {full}: no manifest.yaml there; give a raw-layout folder")
    elif not scene.is_file():
        print(f"  synth      MISSING (scene file {scene} does not exist yet)")
        return 1
    else:
        need = args.render_frames or max(args.frames) + 1
        full, res = render(truncated_scene(scene, out_root, need), out_root, config,
                           args.threads, args.reuse_render)
    print(f"  synth      render           {_fmt(res) if res.status == 'ok' else res.status + ': ' + res.message}")
    if full is None:
        print("  no rendered test folder: the later stages cannot run")
        return 1
    results = [res]
    for n in sorted(set(args.frames)):
        results.extend(run_subset(full, out_root, n, config, args.threads))
    reference = machine_reference(results, out_root, args.reference_frames)
    summary = summarise(results, sorted(set(args.frames)))
    print("per stage (linear fit over the frame counts run; a run that compiled kernels is left "
          "out when a run with them cached exists):")
    print("\n".join(summary["lines"]))
    proj = summary["projection"]
    if proj:
        print(f"one {CAMPAIGN_FRAMES}-frame test, stages measured ({summary['stages_measured']}/"
              f"{len(STAGES)}): {summary['per_test_540_s'] / 60:.1f} min "
              f"(DIC {100 * proj['dic_share']:.0f}%)")
        print(f"campaign of {CAMPAIGN_TESTS} tests: {proj['machine_2core_h']:.1f} h on this "
              f"machine; " + ", ".join(f"{proj[f'nodes_{n}_h']:.1f} h on {n} nodes"
                                       for n in CLUSTER_NODES)
              + f" (nodes like this one, one test per node at a time, +{JOB_START_S} s per job)")
    (out_root / "fullscale.json").write_text(json.dumps(
        {"machine": machine(), "results": [r.__dict__ for r in results],
         "naive_reference": reference,
         **{k: v for k, v in summary.items() if k != "lines"}}, indent=2, default=str))
    return 0 if all(r.status in {"ok", "reused"} for r in results) else 1


if __name__ == "__main__":
    raise SystemExit(main())
