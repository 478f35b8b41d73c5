"""``vppdic ingest TEST_DIR OUT.nc``: validate and synchronise one raw-layout test folder."""
from __future__ import annotations

from vppdic.commands import positive_int
from vppdic.config import IngestConfig
from vppdic.io.config_file import config_help, config_section


def _run(args) -> int:
    from vppdic.stages.ingest import ingest_test

    cfg = config_section(args.config, "ingest")
    import json
    import sys
    from pathlib import Path

    import xarray as xr

    # the same checks as the workflow, which names a test after its folder
    out = ingest_test(args.test_dir, args.out_nc, config=IngestConfig.from_mapping(cfg),
                      hash_workers=args.hash_workers, test_id=Path(args.test_dir).resolve().name)
    with xr.open_dataset(out, engine="h5netcdf") as ds:
        for w in json.loads(ds.attrs.get("plausibility_warnings_json", "[]")):
            print(f"WARNING ({w['code']}): {w['message']}", file=sys.stderr)
    print(out)
    return 0


def register(sub) -> None:
    p = sub.add_parser("ingest", help="validate a raw test folder and write its ingest .nc")
    p.add_argument("test_dir", metavar="TEST_DIR", help="raw-layout folder with manifest.yaml")
    p.add_argument("out_nc", metavar="OUT.nc", help="output netCDF (written atomically)")
    p.add_argument("--config", default=None, help=config_help("ingest"))
    p.add_argument("--hash-workers", type=positive_int, default=2,
                   help="threads hashing the frames (sha256) [2]")
    p.set_defaults(func=_run)
