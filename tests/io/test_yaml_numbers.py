"""Numbers in lab and config YAML: YAML 1.1 reads '040' as octal 32, '0x17' as 23 and
'1:20' as 80 without a word, and '5.1e-2' as a number but '51e-3' as text. Integers in another
base are refused with the line and what YAML made of them; exponent notation is a number."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
import xarray as xr

from vppdic.dic.options import DicOptions
from vppdic.io.config_file import read_config_file
from vppdic.io.yamlsafe import YamlError, load_yaml_strict
from vppdic.stages.ingest import ingest_test
from vppdic.testing.raw_folder import write_example_folder

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("text, base, value", [
    ("040", "octal", 32), ("-012", "octal", -10), ("00", "octal", 0),
    ("0x17", "hexadecimal", 23), ("0b101", "binary", 5), ("1:20", "base 60", 80),
    ("12:30:00", "base 60", 45000)])
def test_integers_in_another_base_are_refused_with_the_line(tmp_path, text, base, value):
    path = tmp_path / "m.yaml"
    path.write_text(f"a: 1\nsection:\n  k: {text}\n")
    with pytest.raises(YamlError) as info:
        load_yaml_strict(path)
    assert str(info.value) == (f"{path}: line 3: '{text}' is read by YAML as the {base} number "
                               f"{value}; expected a plain decimal number (quote it if it is a "
                               f"name, a date or a time)")


def test_exponent_notation_is_a_number_and_quoted_text_stays_text(tmp_path):
    path = tmp_path / "m.yaml"
    path.write_text("a: 51e-3\nb: -2E+5\nc: 5.1e-2\nd: '040'\ne: \"1e-3\"\nf: 1_000\n"
                    "g: 0\nh: 12\ni: 0.5\nj: 0o12\n")
    data = load_yaml_strict(path)
    assert data == {"a": 0.051, "b": -200000.0, "c": 0.051, "d": "040", "e": "1e-3",
                    "f": 1000, "g": 0, "h": 12, "i": 0.5, "j": "0o12"}
    assert isinstance(data["a"], float) and isinstance(data["b"], float)


def _folder(tmp_path, name):
    return write_example_folder(tmp_path / "raw" / "camp" / name, n_frames=3,
                                manifest_overrides={"test_id": name})


def test_manifest_with_exponent_notation_ingests_as_the_decimal_one(tmp_path):
    a, b = _folder(tmp_path, "A"), _folder(tmp_path, "B")
    text = (b / "manifest.yaml").read_text()
    assert "pixel_size_mm: 0.051\n" in text
    (b / "manifest.yaml").write_text(text.replace("pixel_size_mm: 0.051", "pixel_size_mm: 51e-3"))
    with xr.open_dataset(ingest_test(a, tmp_path / "a.nc"), engine="h5netcdf") as da, \
            xr.open_dataset(ingest_test(b, tmp_path / "b.nc"), engine="h5netcdf") as db:
        assert da.attrs["pixel_size_mm"] == db.attrs["pixel_size_mm"] == 0.051


def test_manifest_with_a_leading_zero_is_refused_naming_file_and_line(tmp_path):
    f = _folder(tmp_path, "T01")
    text = (f / "manifest.yaml").read_text()
    (f / "manifest.yaml").write_text(text.replace("height_mm: 40.0", "height_mm: 040"))
    line = text[:text.index("height_mm")].count("\n") + 1
    with pytest.raises(ValueError) as info:
        ingest_test(f, tmp_path / "out.nc")
    assert str(info.value).startswith(f"{f}/manifest.yaml: line {line}: '040' is read by YAML "
                                      f"as the octal number 32; expected a plain decimal number")
    assert not (tmp_path / "out.nc").exists()


def test_config_file_numbers(tmp_path):
    good = tmp_path / "good.yaml"
    good.write_text("dic:\n  convergence_tol: 1e-4\n  subset_px: 25\n")
    cfg = read_config_file(good)
    assert cfg == {"dic": {"convergence_tol": 1e-4, "subset_px": 25}}
    bad = tmp_path / "bad.yaml"
    bad.write_text("dic:\n  subset_px: 025\n")
    with pytest.raises(ValueError, match=f"^{bad}: line 2: '025' is read by YAML as the octal "
                                         f"number 21"):
        read_config_file(bad)
    # a mapping that arrives with the text '1e-4' (Snakemake's YAML 1.1) gives the number
    assert DicOptions.from_mapping({"convergence_tol": "1e-4"}).convergence_tol == 1e-4
    with pytest.raises(ValueError, match="expected a number, got '1e-4 px'"):
        DicOptions.from_mapping({"convergence_tol": "1e-4 px"})


def _dry_run(tmp_path, overlay: str) -> subprocess.CompletedProcess:
    cfg = tmp_path / "overlay.yaml"
    cfg.write_text(overlay)
    return subprocess.run(
        [sys.executable, "-m", "snakemake", "-n", "--cores", "1", "--snakefile",
         str(ROOT / "Snakefile"), "--directory", str(tmp_path / "run"), "--configfile",
         str(ROOT / "workflow/config/config.yaml"), str(cfg)],
        capture_output=True, text=True, timeout=300)


def test_workflow_takes_exponent_notation_and_refuses_a_leading_zero(tmp_path):
    ok = _dry_run(tmp_path, "dic:\n  convergence_tol: 1e-4\n")
    assert ok.returncode == 0, ok.stderr[-2000:]
    bad = _dry_run(tmp_path, "dic:\n  subset_px: 025\n")
    assert bad.returncode != 0
    assert (f"{tmp_path / 'overlay.yaml'}: line 2: '025' is read by YAML as the octal number 21"
            in bad.stdout + bad.stderr)


def test_exponent_numbers_changes_only_options_typed_as_numbers():
    from vppdic.io.config_file import exponent_numbers

    schema = {"properties": {"dic": {"properties": {"convergence_tol": {"type": "number"},
                                                    "interpolation": {"type": "string"}}},
                             "campaign": {"properties": {"campaigns": {"type": "array"}}}}}
    cfg = {"dic": {"convergence_tol": "1e-4", "interpolation": "1e3"},
           "campaign": {"campaigns": ["2e3"]}}
    assert exponent_numbers(cfg, schema) == ["dic.convergence_tol"]
    assert cfg == {"dic": {"convergence_tol": 1e-4, "interpolation": "1e3"},
                   "campaign": {"campaigns": ["2e3"]}}
