"""The single-frame DIC speed benchmark: no timed repeat pays for loading or compiling a kernel."""
import json
import subprocess
import sys

import pytest

SCRIPT = """
import json
from vppdic.bench.dic_speed import report, run
res = run(repeats=1, threads=(1,))
print(json.dumps({"first": res["kernels_first_used_while_timed"], "lines": report(res)}))
"""


@pytest.mark.slow
def test_every_kernel_is_in_use_before_the_first_timed_repeat():
    """In a fresh interpreter (kernels not yet loaded in this process), the warm-up calls every
    path the timed cases take - the cold frame and the warm-started sequence frame - so that
    the numba kernels they use are loaded (or compiled) before the clock runs. A kernel first
    used inside the timed repeats would add its load or compile time to one repeat and
    flatter or spoil the spread; the report would say so."""
    out = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True,
                         timeout=900, check=True)
    res = json.loads(out.stdout.strip().splitlines()[-1])
    assert res["first"] == 0, res["lines"]
    assert not any("warning" in line for line in res["lines"])
    assert any(line.lstrip().startswith("sequence t1") for line in res["lines"])
