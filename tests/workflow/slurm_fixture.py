"""Fixtures and helpers for the SLURM workflow tests (imported explicitly by test_slurm.py).

``slurm_cluster`` makes sure a single-node SLURM answers on the local host: it uses a running one,
or starts one with ``.ci/slurm-setup.sh`` (root only), or skips with the reason.
"""
from __future__ import annotations

import importlib.util
import os
import shutil
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
SETUP_SCRIPT = REPO / ".ci" / "slurm-setup.sh"
SLURM_PROFILE = REPO / "workflow" / "profiles" / "slurm"
# Snakemake waits this long before its first status check (plugin default 40 s).
INIT_SECONDS = 2


def sinfo_answers() -> bool:
    """True when `sinfo` reaches a controller that has a usable node."""
    if shutil.which("sinfo") is None:
        return False
    try:
        out = subprocess.run(["sinfo", "-h", "-N", "-o", "%t"], capture_output=True,
                             text=True, timeout=15)
    except (subprocess.TimeoutExpired, OSError):
        return False
    return out.returncode == 0 and any(s.strip().rstrip("*") in {"idle", "mix", "alloc"}
                                       for s in out.stdout.split())


def start_local_slurm() -> str | None:
    """Start SLURM with the CI script; return None on success, else the reason it could not."""
    if os.geteuid() != 0:
        return "not root: .ci/slurm-setup.sh needs root to install and start SLURM"
    if not SETUP_SCRIPT.is_file():
        return f"{SETUP_SCRIPT} is missing"
    if shutil.which("slurmctld") is None and shutil.which("apt-get") is None:
        return "SLURM is not installed and there is no apt-get to install slurm-wlm"
    try:
        run = subprocess.run(["bash", str(SETUP_SCRIPT)], capture_output=True, text=True,
                             timeout=600)
    except subprocess.TimeoutExpired:
        return ".ci/slurm-setup.sh did not finish within 10 min"
    if run.returncode != 0:
        return f".ci/slurm-setup.sh failed ({run.returncode}): {run.stderr[-800:]}"
    return None if sinfo_answers() else "SLURM started but sinfo shows no usable node"


@pytest.fixture(scope="session")
def slurm_cluster() -> str:
    """Name of the partition of a running local SLURM; skips when none can be had."""
    if importlib.util.find_spec("snakemake_executor_plugin_slurm") is None:
        pytest.skip('snakemake-executor-plugin-slurm is not installed: pip install -e ".[slurm]"')
    if not sinfo_answers():
        reason = start_local_slurm()
        if reason:
            pytest.skip(f"no local SLURM: {reason}")
    out = subprocess.run(["sinfo", "-h", "-o", "%P"], capture_output=True, text=True,
                         check=True, timeout=15)
    parts = [p.strip() for p in out.stdout.split() if p.strip()]
    default = [p for p in parts if p.endswith("*")]
    return (default or parts)[0].rstrip("*")


def slurm_env(partition: str) -> dict[str, str]:
    """Environment for `snakemake --profile workflow/profiles/slurm` on the local cluster.

    No accounting database here, so job status must come from squeue; the node has
    the CPUs of the local host, so DIC jobs ask for at most that many.
    """
    env = dict(os.environ)
    env.update({
        "VPPDIC_SLURM_PARTITION": partition,
        "VPPDIC_SLURM_STATUS_COMMAND": "squeue",
        "VPPDIC_SLURM_DIC_THREADS": str(min(4, os.cpu_count() or 1)),
    })
    env.pop("VPPDIC_SLURM_ACCOUNT", None)
    return env


def slurm_snakemake_args() -> list[str]:
    """Command-line flags on top of the profile that suit a one-node test cluster."""
    return ["--workflow-profile", str(SLURM_PROFILE),
            "--slurm-init-seconds-before-status-checks", str(INIT_SECONDS),
            "--seconds-between-status-checks", "2", "--latency-wait", "5", "--retries", "0"]


def scontrol_job(job_id: str) -> dict[str, str]:
    """`scontrol show job` as key -> value (finished jobs stay visible for MinJobAge)."""
    out = subprocess.run(["scontrol", "-o", "show", "job", job_id], capture_output=True,
                         text=True, check=True, timeout=15).stdout
    fields = {}
    for token in out.split():
        key, sep, value = token.partition("=")
        if sep:
            fields[key] = value
    return fields
