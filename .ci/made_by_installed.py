"""Check that every result file under RESULTS was written by an installed vppdic (not the
checkout's sources): its provenance records git_commit 'unknown', which only a package
outside any git checkout writes. Exit 1, naming the files, otherwise."""
import sys
from pathlib import Path

import h5py


def main(results: str) -> int:
    files = sorted(Path(results).rglob("*.nc")) + sorted(Path(results).rglob("*.h5"))
    if not files:
        print(f"{results}: no result files", file=sys.stderr)
        return 1
    wrong = []
    for f in files:
        with h5py.File(f, "r") as h:
            commit = h.attrs.get("git_commit")
        commit = commit.decode() if isinstance(commit, bytes) else commit
        if commit != "unknown":
            wrong.append(f"{f}: git_commit {commit!r}")
    if wrong:
        print("made by a checkout, not the installed package:\n" + "\n".join(wrong),
              file=sys.stderr)
        return 1
    print(f"[ci:wheel] {len(files)} result files, all made by the installed package")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
