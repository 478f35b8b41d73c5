"""One function per workflow rule: paths and a config section in, one result file out.

``CODE_VERSIONS`` holds a version string per stage. Rules pass it as a ``param`` so that a
change of a stage's numerical behaviour (bump its version here) re-runs that stage and
everything downstream; plain refactors that do not change results need no bump.
"""
CODE_VERSIONS: dict[str, str] = {
    "synth": "2",
    "ingest": "2",
    "dic": "3",
    "strain": "1",
    "profiles": "1",
    "stiffness": "2",
    "models": "4",
    "report": "2",
    "compare": "1",
}
