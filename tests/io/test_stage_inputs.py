"""Stage inputs and config files handed to a command: a wrong one is named, with what was
expected, before anything is computed or written."""
import json

import numpy as np
import pytest
import xarray as xr

from vppdic.cli import main
from vppdic.config import load_sections
from vppdic.io.config_file import DEFAULT_CONFIG, read_config_file
from vppdic.io.stage_files import KINDS, open_stage_file


def _write(path, variables=(), attrs=None):
    ds = xr.Dataset({v: ("i", np.zeros(3)) for v in variables}, attrs=attrs or {})
    ds.to_netcdf(path, engine="h5netcdf")
    return path


def test_a_file_of_its_kind_opens_and_any_other_is_named(tmp_path):
    ingest = _write(tmp_path / "ingest.nc", ["load_N"], {"ingest_status": "ok", "test_id": "t1"})
    dic = _write(tmp_path / "dic.nc", ["u", "v", "status"])
    garbage = tmp_path / "garbage.nc"
    garbage.write_bytes(b"not an HDF5 file\n" * 10)
    with open_stage_file(ingest, "ingest") as ds:
        assert ds.attrs["test_id"] == "t1"
    with open_stage_file(dic, "dic") as ds:
        assert set(ds.data_vars) == {"u", "v", "status"}
    with pytest.raises(ValueError, match=r"dic\.nc: not an ingest result file \(no attribute "
                                         r"'ingest_status'\); give the file "
                                         r"made by vppdic ingest"):
        open_stage_file(dic, "ingest")
    with pytest.raises(ValueError, match=r"ingest\.nc: not a dic result file \(no variable 'u', "
                                         r"variable 'v', variable 'status'\)"):
        open_stage_file(ingest, "dic")
    with pytest.raises(ValueError, match=r"garbage\.nc: not a readable netCDF-4 file .*expected "
                                         r"the strain result file, made by vppdic strain"):
        open_stage_file(garbage, "strain")
    with pytest.raises(ValueError, match=r"missing\.nc: not found; expected the models result"):
        open_stage_file(tmp_path / "missing.nc", "models")
    with pytest.raises(ValueError, match=r": is a folder; expected the profiles result"):
        open_stage_file(tmp_path, "profiles")


def test_a_failed_ingest_stub_is_still_an_ingest_file(tmp_path):
    stub = _write(tmp_path / "stub.nc", attrs={"ingest_status": "failed", "test_id": "t2",
                                                "ingest_error": "no load log"})
    with open_stage_file(stub, "ingest") as ds:
        assert ds.attrs["ingest_status"] == "failed"


def test_every_kind_names_the_command_that_makes_it():
    for kind, spec in KINDS.items():
        assert spec.made_by.startswith(f"vppdic {kind} ")
        assert f"results/{kind}/<test>.nc" in spec.made_by
        assert spec.attrs or spec.variables


def test_the_default_config_is_used_where_it_exists_and_the_defaults_elsewhere(tmp_path,
                                                                              monkeypatch, caplog):
    monkeypatch.chdir(tmp_path)
    with caplog.at_level("WARNING"):
        assert read_config_file(None) == {}
    assert "built-in defaults" in caplog.text and DEFAULT_CONFIG in caplog.text
    cfg = tmp_path / DEFAULT_CONFIG
    cfg.parent.mkdir(parents=True)
    cfg.write_text("models:\n  jcp_solver: fe\n")
    assert read_config_file(None) == {"models": {"jcp_solver": "fe"}}
    assert read_config_file("") == {}
    (tmp_path / "empty.yaml").write_text("# nothing but a comment\n")
    assert read_config_file(tmp_path / "empty.yaml") == {}


@pytest.mark.parametrize("text, message", [
    (None, r"nope\.yaml: config file not found; expected a workflow config YAML"),
    ("- dic\n- models\n", r"c\.yaml: top level is a list; expected a mapping of sections"),
    ("dic: [\n", r"c\.yaml: line 2: not valid YAML \("),
    (b"dic:\n  subset_px: 25\n\xff\xfe", r"c\.yaml: not UTF-8 text"),
])
def test_a_bad_config_file_is_named(tmp_path, text, message):
    path = tmp_path / ("nope.yaml" if text is None else "c.yaml")
    if isinstance(text, bytes):
        path.write_bytes(text)
    elif text is not None:
        path.write_text(text)
    with pytest.raises(ValueError, match=message):
        read_config_file(path)


def test_commands_run_outside_a_checkout_and_name_a_wrong_input(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)  # no workflow/config/config.yaml here
    assert main(["config"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out == {k: v.to_dict() for k, v in load_sections({}).items()}
    assert out["dic"]["subset_px"] == 25 and out["dic"]["step_px"] == 8

    dic = _write(tmp_path / "dic.nc", ["u", "v", "status"])
    for argv, message in [
        (["models", "missing.nc", "m.nc"], "missing.nc: not found; expected the ingest result"),
        (["models", str(dic), "m.nc", "--config", "nope.yaml"], "nope.yaml: config file not found"),
        (["stiffness", str(dic), "", "s.nc"], "dic.nc: not an ingest result file"),
        (["strain", "missing.nc", "s.nc"], "missing.nc: not found; expected the dic result"),
        (["dic", str(dic), "d.nc"], "dic.nc: not an ingest result file"),
        (["synth", "no-such-scene"], "no-such-scene: scene file not found; expected a scene "
                                     "YAML (docs/design.md, 4.1) or the name of a shipped scene: "
                                     "demo-S50-23kPa"),
    ]:
        assert main(argv) == 2, argv
        err = capsys.readouterr().err
        assert message in err, (argv, err)
        assert "Traceback" not in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["dic.nc"]  # nothing written


@pytest.mark.parametrize("command, section", [
    (["dic", "i.nc", "d.nc"], "dic"), (["strain", "d.nc", "s.nc"], "strain"),
    (["ingest", "raw/t", "i.nc"], "ingest"), (["models", "i.nc", "m.nc"], "models"),
    (["stiffness", "i.nc", "", "s.nc"], "stiffness"), (["report", "t1"], "report"),
])
def test_every_command_reads_its_section_of_the_checkout_config(tmp_path, monkeypatch, capsys,
                                                                 command, section):
    monkeypatch.chdir(tmp_path)
    cfg = tmp_path / DEFAULT_CONFIG
    cfg.parent.mkdir(parents=True)
    cfg.write_text(f"{section}:\n  no_such_option: 1\n")
    assert main(command) == 2
    err = capsys.readouterr().err
    assert f"config {section}: unknown key(s) no_such_option" in err, err
    cfg.write_text(f"{section}: 3\n")
    assert main(command) == 2
    assert f"{DEFAULT_CONFIG}: section '{section}': found 3; expected a mapping" in \
        capsys.readouterr().err


def test_outputs_that_would_replace_an_input_a_folder_or_raw_data_are_refused(tmp_path):
    from vppdic.io.stage_files import check_output_path

    raw_test = tmp_path / "raw" / "campaign" / "T-01"
    raw_test.mkdir(parents=True)
    ingest = _write(tmp_path / "ingest.nc", ["load_N"], {"ingest_status": "ok", "test_id": "t"})
    assert check_output_path(tmp_path / "results" / "m.nc", [ingest]) == tmp_path / "results" / "m.nc"
    with pytest.raises(ValueError, match=r"ingest\.nc: is also an input of this stage"):
        check_output_path(tmp_path / "sub" / ".." / "ingest.nc", [ingest])
    with pytest.raises(ValueError, match=r"results: is a folder; expected the path of the output"):
        (tmp_path / "results").mkdir()
        check_output_path(tmp_path / "results", [ingest])
    with pytest.raises(ValueError, match=r"lies inside the raw test folder .*T-01; nothing under "
                                         r"raw data is written"):
        check_output_path(raw_test / "out.nc", raw_folder=raw_test)
    with pytest.raises(ValueError, match=r"lies inside the raw data folder .*raw; nothing"):
        check_output_path(tmp_path / "raw" / "campaign" / "T-01.nc", raw_folder=raw_test)
    check_output_path(tmp_path / "results" / "ingest" / "T-01.nc", raw_folder=raw_test)
    # a project that itself lives under some ".../raw/..." folder, its data elsewhere
    other = tmp_path / "raw" / "project" / "data" / "campaign" / "T-02"
    other.mkdir(parents=True)
    check_output_path(tmp_path / "raw" / "project" / "results" / "T-02.nc", raw_folder=other)


def test_stage_commands_refuse_a_bad_output_before_any_work(tmp_path, monkeypatch, capsys):
    from vppdic.testing.raw_folder import write_example_folder

    monkeypatch.chdir(tmp_path)
    folder = write_example_folder(tmp_path / "raw" / "demo" / "S50-91kPa-01")
    before = sorted(p.relative_to(folder) for p in folder.rglob("*"))
    ingest = tmp_path / "results" / "ingest" / f"{folder.name}.nc"
    for argv, message in [
        (["ingest", str(folder), str(folder / "out.nc")], "lies inside the raw test folder"),
        (["ingest", str(folder), str(folder.parent / "out.nc")], "lies inside the raw data folder"),
    ]:
        assert main(argv) == 2, argv
        assert message in capsys.readouterr().err
    assert sorted(p.relative_to(folder) for p in folder.rglob("*")) == before  # raw untouched
    assert main(["ingest", str(folder), str(ingest)]) == 0
    capsys.readouterr()
    for argv, message in [
        (["models", str(ingest), str(ingest)], "is also an input of this stage"),
        (["models", str(ingest), str(tmp_path / "results")], "results: is a folder"),
        (["stiffness", str(ingest), str(tmp_path / "no-profiles.nc"), "s.nc"],
         "no-profiles.nc: not found; expected the profiles result file"),
    ]:
        assert main(argv) == 2, argv
        assert message in capsys.readouterr().err
    with open_stage_file(ingest, "ingest") as ds:  # still the ingest file
        assert ds.attrs["ingest_status"] == "ok"
    assert not (tmp_path / "s.nc").exists()


def test_later_stages_refuse_outputs_inside_the_raw_data_their_inputs_came_from(tmp_path):
    """The ingest file names its raw test folder; every later result names its inputs, so a
    strain or report output is traced back to the raw folder through the chain of files."""
    from vppdic.io.stage_files import check_output_folder, check_output_path, recorded_test_folders

    raw_test = tmp_path / "raw" / "campaign" / "T-01"
    raw_test.mkdir(parents=True)
    (raw_test / "load.csv").write_text("Time (s),Load (N)\n0,0\n")
    ingest = _write(tmp_path / "ingest.nc", ["load_N"],
                    {"ingest_status": "ok", "test_id": "T-01", "test_folder": str(raw_test)})
    dic = _write(tmp_path / "dic.nc", ["u", "v", "status"],
                 {"input_sha256_json": json.dumps({str(ingest): "0" * 64})})
    strain = _write(tmp_path / "strain.nc", ["exx", "eyy", "exy"],
                    {"input_sha256_json": json.dumps({str(dic): "0" * 64})})
    assert recorded_test_folders([strain]) == [raw_test.resolve()]
    assert recorded_test_folders([tmp_path / "missing.nc", tmp_path]) == []
    for out, inputs in [(raw_test / "load.csv", [ingest]), (raw_test / "new.nc", [dic]),
                        (raw_test / "sub" / "p.nc", [strain, dic, ingest]),
                        (tmp_path / "raw" / "campaign" / "x.nc", [strain])]:
        with pytest.raises(ValueError, match=r"lies inside the raw (test|data) folder"):
            check_output_path(out, inputs, kind="profiles")
    with pytest.raises(ValueError, match=r"lies inside the raw test folder"):
        check_output_folder(raw_test / "figures", [ingest])
    assert check_output_path(tmp_path / "results" / "p.nc", [strain]) == tmp_path / "results" / "p.nc"
    assert (raw_test / "load.csv").read_text() == "Time (s),Load (N)\n0,0\n"


def test_an_existing_file_is_replaced_only_by_a_result_of_its_own_kind(tmp_path):
    from vppdic.io.stage_files import REPORT, check_output_folder, check_output_path

    ingest = _write(tmp_path / "ingest.nc", ["load_N"], {"ingest_status": "ok", "test_id": "t"})
    earlier = _write(tmp_path / "models.nc", ["vppb_load_N", "jcp_load_N"])
    notes = tmp_path / "notes.txt"
    notes.write_text("lab notebook\n")
    assert check_output_path(earlier, [ingest], kind="models") == earlier
    for out, kind, what in [(notes, "models", "models"), (earlier, "dic", "dic"),
                            (ingest, REPORT, "report")]:
        with pytest.raises(ValueError, match=rf"exists and is not an earlier {what} result file"):
            check_output_path(out, [], kind=kind)
    assert notes.read_text() == "lab notebook\n"
    with pytest.raises(ValueError, match=r"notes\.txt: exists and is not a folder"):
        check_output_folder(notes, [ingest])


def test_stage_commands_never_write_into_the_raw_folder(tmp_path, monkeypatch, capsys):
    """Every stage command, given an output in the raw test folder (a new file or one of the
    raw files), refuses it before any work and leaves the raw folder byte-identical."""
    import hashlib

    from vppdic.testing.raw_folder import write_example_folder

    monkeypatch.chdir(tmp_path)
    folder = write_example_folder(tmp_path / "raw" / "demo" / "S50-91kPa-01")

    def state():
        return {p.relative_to(folder): hashlib.sha256(p.read_bytes()).hexdigest()
                for p in sorted(folder.rglob("*")) if p.is_file()}

    before = state()
    ingest = tmp_path / "results" / "ingest" / f"{folder.name}.nc"
    assert main(["ingest", str(folder), str(ingest)]) == 0
    dic = _write(tmp_path / "dic.nc", ["u", "v", "status"],
                 {"input_sha256_json": json.dumps({str(ingest): "0" * 64})})
    frame = sorted((folder / "images").iterdir())[0]
    capsys.readouterr()
    for argv in [["dic", str(ingest), str(frame)],
                 ["models", str(ingest), str(folder / "load.csv")],
                 ["stiffness", str(ingest), "", str(folder / "manifest.yaml")],
                 ["strain", str(dic), str(folder / "strain.nc")],
                 ["profiles", str(tmp_path / "s.nc"), str(dic), str(ingest), str(folder / "p.nc")],
                 ["profiles", str(tmp_path / "s.nc"), str(dic), str(ingest), "p.nc",
                  "--figures-dir", str(folder)],
                 ["report", folder.name, "--out", str(folder / "table_vi.h5")],
                 ["report", folder.name, "--out", "r.h5", "--figures", str(folder / "fig")]]:
        assert main(argv) == 2, argv
        assert "lies inside the raw test folder" in capsys.readouterr().err, argv
    assert state() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["dic.nc", "raw", "results"]
