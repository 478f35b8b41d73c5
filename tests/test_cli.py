import subprocess
import sys


def test_help_lists_subcommands():
    out = subprocess.run([sys.executable, "-m", "vppdic", "--help"], capture_output=True,
                         text=True, check=True).stdout
    assert "config" in out


def test_config_command_reports_bad_key(tmp_path):
    bad = tmp_path / "c.yaml"
    bad.write_text("dic:\n  subset_px: 24\n")
    res = subprocess.run([sys.executable, "-m", "vppdic", "config", str(bad)],
                         capture_output=True, text=True)
    assert res.returncode == 2
    assert "dic.subset_px = 24" in res.stderr


def test_a_terminated_command_removes_its_temporary_file(tmp_path, monkeypatch, capsys):
    """SIGTERM (a scheduler's or a user's kill) unwinds like Ctrl-C: the atomic write in
    progress removes its temporary file and the output never appears."""
    import os
    import signal
    import time

    import vppdic.stages.models as models_stage
    from vppdic.cli import main
    from vppdic.io.provenance import atomic_path

    out = tmp_path / "out.nc"

    def killed_while_writing(ingest_nc, out_nc, **_):
        with atomic_path(out_nc) as tmp:
            tmp.write_bytes(b"half a result")
            os.kill(os.getpid(), signal.SIGTERM)
            time.sleep(5)  # the handler interrupts this
        raise AssertionError("not interrupted")

    monkeypatch.setattr(models_stage, "run_models", killed_while_writing)
    before = signal.getsignal(signal.SIGTERM)
    assert main(["models", "--config", "", "in.nc", str(out)]) == 130
    assert "vppdic models: interrupted" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []
    assert signal.getsignal(signal.SIGTERM) is before  # the handler is the command's only


def test_output_to_a_closed_pipe_and_unwritable_outputs_give_no_traceback(tmp_path):
    shell = subprocess.run(f"{sys.executable} -m vppdic config --schema | head -1",
                           shell=True, capture_output=True, text=True)
    assert shell.stdout.startswith("$schema") and "Traceback" not in shell.stderr
    (tmp_path / "afile").write_text("x")
    r = subprocess.run([sys.executable, "-m", "vppdic", "models", "--config", "", "in.nc",
                        str(tmp_path / "afile" / "out.nc")], capture_output=True, text=True)
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert "afile is a file, not a folder" in r.stderr


def test_the_first_dic_run_says_it_compiles_the_kernels(tmp_path, monkeypatch, capsys):
    from pathlib import Path

    import vppdic.kernel_cache as kc
    import vppdic.stages.dic as dic_stage
    from vppdic.cli import main

    monkeypatch.setattr(dic_stage, "run_dic", lambda ingest, out, **_: Path(out))
    for cached, says in [([], True), ([Path("dic/__pycache__/icgn.solve_many-1.py311.nbi")],
                                      False)]:
        monkeypatch.setattr(kc, "cached_files", lambda cached=cached: cached)
        assert main(["dic", "--config", "", "in.nc", str(tmp_path / "out.nc")]) == 0
        assert ("numba compiles them on this first run" in capsys.readouterr().err) is says


def test_thread_and_worker_counts_below_one_are_refused_by_name(capsys):
    import pytest

    from vppdic.cli import main

    for argv, option in [(["ingest", "T", "o.nc", "--hash-workers", "-3"], "--hash-workers"),
                         (["synth", "demo-S50-91kPa", "--threads", "0"], "--threads"),
                         (["dic", "i.nc", "o.nc", "--threads", "0"], "--threads")]:
        with pytest.raises(SystemExit) as exit_:
            main(argv)
        assert exit_.value.code == 2
        assert f"argument {option}: expected a whole number >= 1" in capsys.readouterr().err


def test_report_writes_under_the_results_folder_it_reads(tmp_path, monkeypatch, capsys):
    import vppdic.stages.report as report_stage
    from vppdic.cli import main

    seen = {}

    def fake_report(ingest, models, stiffness, profiles, out, *, figures_dir, **_):
        seen.update(ingest=ingest, out=out, figures=figures_dir)

    monkeypatch.setattr(report_stage, "run_report", fake_report)
    assert main(["report", "--config", "", "T1", "--results", str(tmp_path / "res")]) == 0
    assert seen == {"ingest": [f"{tmp_path}/res/ingest/T1.nc"],
                    "out": f"{tmp_path}/res/report/table_vi.h5",
                    "figures": f"{tmp_path}/res/figures"}
    assert capsys.readouterr().out.strip() == f"{tmp_path}/res/report/table_vi.h5"
