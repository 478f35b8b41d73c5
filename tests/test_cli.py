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
