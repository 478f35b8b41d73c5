"""``vppdic dic INGEST.nc OUT.nc [--threads N] [--config YAML] [--frames A B]``."""
from __future__ import annotations

from vppdic.commands import positive_int
from vppdic.config import DicConfig
from vppdic.io.config_file import config_help, config_section


def _run(args) -> int:
    import sys

    from vppdic.kernel_cache import cached_files
    from vppdic.stages.dic import run_dic

    cfg = config_section(args.config, "dic")
    frames = tuple(args.frames) if args.frames else None
    if not any(p.name.startswith("icgn.") for p in cached_files()):
        print("vppdic dic: no compiled DIC kernels in the cache yet: numba compiles them on "
              "this first run (1-3 minutes on 2 cores, once; later runs load them)",
              file=sys.stderr)
    print(run_dic(args.ingest_nc, args.out_nc, config=DicConfig.from_mapping(cfg),
                  threads=args.threads, frames=frames))
    return 0


def register(sub) -> None:
    p = sub.add_parser("dic", help="subset DIC (IC-GN, ZNSSD, affine, cubic B-spline) of a test")
    p.add_argument("ingest_nc", metavar="INGEST.nc", help="results/ingest/<test>.nc")
    p.add_argument("out_nc", metavar="OUT.nc", help="output DIC netCDF (written atomically)")
    p.add_argument("--threads", type=positive_int, default=None,
                   help="threads (numba + OpenCV; default: all cores)")
    p.add_argument("--config", default=None, help=config_help("dic"))
    p.add_argument("--frames", type=int, nargs=2, metavar=("START", "STOP"), default=None,
                   help="only frames START..STOP-1 (chunk of a test)")
    p.set_defaults(func=_run)
