"""Both benchmark front-ends (``vppdic bench NAME``, ``python -m vppdic.bench NAME``) list the
same benchmarks, and every listed one answers ``--help`` under its own front-end's name."""
import pytest

from vppdic.bench import HELPERS, available
from vppdic.bench.__main__ import main as module_main
from vppdic.cli import main as cli_main


def test_helpers_are_not_listed_and_every_module_is_one_or_the_other():
    import pkgutil

    import vppdic.bench

    modules = {m.name for m in pkgutil.iter_modules(vppdic.bench.__path__)
               if not m.name.startswith("_")}
    assert HELPERS <= modules
    assert {n.replace("-", "_") for n in available()} == modules - HELPERS


@pytest.mark.parametrize("name", available())
def test_every_benchmark_answers_help_in_both_front_ends(name, capsys):
    for run, prog in [(lambda a: cli_main(["bench", *a]), f"vppdic bench {name}"),
                      (module_main, f"python -m vppdic.bench {name}")]:
        with pytest.raises(SystemExit) as exit_:
            run([name, "--help"])
        assert exit_.value.code == 0
        out = capsys.readouterr().out
        assert out.startswith(f"usage: {prog}"), out[:200]


@pytest.mark.parametrize("helper", sorted(HELPERS))
def test_a_helper_module_is_refused_by_name_in_both_front_ends(helper, capsys):
    assert module_main([helper, "--help"]) == 2
    assert "unknown benchmark" in capsys.readouterr().err
    assert cli_main(["bench", helper.replace("_", "-"), "--help"]) == 2
    assert "unknown benchmark" in capsys.readouterr().err
