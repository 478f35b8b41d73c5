"""The SLURM profile against a real single-node SLURM on the local host (docs/cluster.md).

The fixture starts slurmctld + slurmd + munged with .ci/slurm-setup.sh when `sinfo` does not
answer, or skips. Test 1 proves that the executor plugin and the profile reach the cluster
(per-rule threads/memory/runtime as sbatch saw them, array jobs); test 2 runs one short demo
test through SLURM and compares every result file with a `--cores 2` run of the same tree.
"""
from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from vppdic.testing.demo import write_demo_campaign

sys.path.insert(0, str(Path(__file__).resolve().parent))
from slurm_fixture import (REPO, scontrol_job, slurm_cluster, slurm_env,  # noqa: E402,F401
                           slurm_snakemake_args)
from wfhelpers import copy_repo  # noqa: E402

pytestmark = pytest.mark.slurm

# The trivial workflow uses the profile's rule names, so the profile's per-rule settings apply:
# `ingest` (array rule, 1 thread), `strain` (4000 MB, 30 min), `dic` (VPPDIC_SLURM_DIC_THREADS).
TRIVIAL = r'''
N = 3

rule all:
    input: expand("out/strain_{i}.txt", i=range(N)), "out/dic.txt"

rule ingest:
    output: "out/ingest_{i}.txt"
    log: "logs/ingest_{i}.log"
    shell: "echo job=$SLURM_JOB_ID array=${{SLURM_ARRAY_JOB_ID:-none}} cpus=${{SLURM_CPUS_PER_TASK:-unset}} threads={threads} > {output}"

rule strain:
    input: "out/ingest_{i}.txt"
    output: "out/strain_{i}.txt"
    log: "logs/strain_{i}.log"
    shell: "echo job=$SLURM_JOB_ID array=${{SLURM_ARRAY_JOB_ID:-none}} cpus=${{SLURM_CPUS_PER_TASK:-unset}} threads={threads} > {output}"

rule dic:
    input: expand("out/ingest_{i}.txt", i=range(N))
    output: "out/dic.txt"
    log: "logs/dic.log"
    shell: "echo job=$SLURM_JOB_ID array=${{SLURM_ARRAY_JOB_ID:-none}} cpus=${{SLURM_CPUS_PER_TASK:-unset}} threads={threads} > {output}"
'''


def _fields(path: Path) -> dict[str, str]:
    return dict(tok.split("=", 1) for tok in path.read_text().split())


def _mem_mb(job: dict[str, str]) -> int:
    value = job["MinMemoryNode"]
    assert value.endswith("M"), value
    return int(value[:-1])


def _run(cmd: list[str], cwd: Path, env=None, timeout=600) -> subprocess.CompletedProcess:
    run = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)
    assert run.returncode == 0, f"{' '.join(cmd)} failed:\n{run.stderr[-4000:]}"
    return run


def test_trivial_workflow_runs_through_slurm_with_profile_resources(slurm_cluster, tmp_path):
    (tmp_path / "Snakefile").write_text(TRIVIAL)
    env = slurm_env(slurm_cluster)
    _run([sys.executable, "-m", "snakemake", *slurm_snakemake_args()], tmp_path, env=env)

    ingest = [_fields(tmp_path / f"out/ingest_{i}.txt") for i in range(3)]
    strain = [_fields(tmp_path / f"out/strain_{i}.txt") for i in range(3)]
    dic = _fields(tmp_path / "out/dic.txt")
    # Every job ran inside a SLURM allocation (not as a local fallback), each its own job.
    ids = [f["job"] for f in ingest + strain] + [dic["job"]]
    assert all(re.fullmatch(r"\d+", i) for i in ids), ids
    assert len(set(ids)) == 7
    # The three ingest jobs were ready together: the profile submits them as one array.
    assert {f["array"] for f in ingest} != {"none"}
    assert len({f["array"] for f in ingest}) == 1

    # What sbatch was given, as the controller recorded it (profile set-resources / set-threads).
    job = scontrol_job(strain[0]["job"])
    assert job["TimeLimit"] == "00:30:00"
    assert _mem_mb(job) == pytest.approx(4000, abs=2)  # arrays add ~1 MB for their payload
    assert job["Partition"] == slurm_cluster
    assert job["JobState"] == "COMPLETED"
    dic_threads = int(env["VPPDIC_SLURM_DIC_THREADS"])
    assert int(dic["cpus"]) == dic_threads and int(dic["threads"]) == dic_threads
    assert _mem_mb(scontrol_job(dic["job"])) == pytest.approx(6000, abs=2)
    assert ingest[0]["cpus"] in {"1", "unset"}  # SLURM leaves it unset for 1 CPU


# ---------------------------------------------------------------------------------------------
# Demo campaign: SLURM against --cores 2 in the same copy of the tree.

PROVENANCE_ONLY = {"created_utc", "DIMENSION_LIST", "REFERENCE_LIST"}


def _demo_config(work: Path) -> list[str]:
    """One short demo test (91 kPa, 7 frames; ``vppdic.testing.demo``): every stage and every
    rule of the workflow, at a fraction of the full demo's time."""
    write_demo_campaign(work / "demo_scenes", work / "demo_campaign.yaml", "short",
                        vacua=("91kPa",))
    return ["--configfile", "workflow/config/config.yaml", "demo_campaign.yaml"]


def _input_hashes(value) -> dict[str, str]:
    """Input sha256s, less those of result files (they hold their own creation time)."""
    hashes = json.loads(value)
    return {k: ("<result file>" if k.startswith("results/") else v) for k, v in hashes.items()}


def _h5_content(path: Path) -> dict[str, object]:
    """Every dataset's values and every attribute of a netCDF/HDF5 file, minus provenance time."""
    import h5py

    found: dict[str, object] = {}

    def visit(name, obj):
        for key, val in obj.attrs.items():
            if key == "input_sha256_json":
                found[f"{name}@{key}"] = json.dumps(_input_hashes(val), sort_keys=True)
            elif key not in PROVENANCE_ONLY:
                found[f"{name}@{key}"] = val
        if isinstance(obj, h5py.Dataset):
            found[name] = obj[()]

    with h5py.File(path, "r") as f:
        visit("/", f)
        f.visititems(visit)
    return found


def _same(a, b) -> bool:
    a, b = np.asarray(a), np.asarray(b)
    if a.shape != b.shape or a.dtype.kind != b.dtype.kind:
        return False
    if a.dtype.kind in "fc":
        return bool(np.array_equal(a, b, equal_nan=True))
    return bool(np.array_equal(a, b))


@pytest.mark.slow
def test_demo_campaign_through_slurm_equals_local_run(slurm_cluster, tmp_path):
    work = tmp_path / "repo"
    copy_repo(work, skip=("results/",))  # the local run's results/ must hold only its own files
    smk = [sys.executable, "-m", "snakemake", *_demo_config(work)]
    _run([*smk, "--cores", "2"], work, timeout=900)
    (work / "results").rename(work / "results_local")
    _run([*smk, *slurm_snakemake_args()], work, env=slurm_env(slurm_cluster), timeout=900)

    local = sorted(p.relative_to(work / "results_local")
                   for p in (work / "results_local").rglob("*") if p.is_file())
    remote = sorted(p.relative_to(work / "results")
                    for p in (work / "results").rglob("*") if p.is_file())
    local = [p for p in local if not str(p).startswith("logs/")]
    remote = [p for p in remote if not str(p).startswith("logs/")]
    assert remote == local
    data = [p for p in local if p.suffix in {".nc", ".h5"}]
    assert data, "the demo campaign wrote no netCDF/HDF5 results"
    for rel in data:
        a, b = _h5_content(work / "results_local" / rel), _h5_content(work / "results" / rel)
        assert sorted(a) == sorted(b), rel
        differ = [k for k in a if not _same(a[k], b[k])]
        assert not differ, f"{rel}: SLURM and --cores 2 differ in {differ[:10]}"
    # Rendered images, logs in the lab's formats, manifests and tables: byte for byte.
    for rel in (p for p in local if p.suffix in {".csv", ".tif", ".tiff", ".yaml"}):
        assert (work / "results" / rel).read_bytes() == (work / "results_local" / rel).read_bytes(), rel
