"""``vppdic strain DIC.nc OUT.nc`` and ``vppdic profiles STRAIN.nc DIC.nc INGEST.nc OUT.nc``."""
from __future__ import annotations

from vppdic.config import StrainConfig
from vppdic.io.config_file import config_help, config_section


def _config(args) -> StrainConfig:
    cfg = config_section(args.config, "strain")
    for name, key in (("window", "window_points"), ("measure", "measure"),
                      ("band_mm", "band_mm")):
        if getattr(args, name, None) is not None:  # 0 is a value (refused by the check)
            cfg[key] = getattr(args, name)
    return StrainConfig.from_mapping(cfg)


def _run_strain(args) -> int:
    from vppdic.stages.strain import run_strain

    print(run_strain(args.dic_nc, args.out_nc, config=_config(args), ingest_nc=args.ingest))
    return 0


def _run_profiles(args) -> int:
    from vppdic.stages.strain import run_profiles

    print(run_profiles(args.strain_nc, args.dic_nc, args.ingest_nc, args.out_nc,
                       config=_config(args), figures_dir=args.figures_dir))
    return 0


def register(sub) -> None:
    p = sub.add_parser("strain", help="strain field (exx, eyy, exy) of a DIC result by local "
                                      "affine fits")
    p.add_argument("dic_nc", metavar="DIC.nc", help="results/dic/<test>.nc")
    p.add_argument("out_nc", metavar="OUT.nc", help="output strain netCDF (written atomically)")
    p.add_argument("--config", default=None, help=config_help("strain"))
    p.add_argument("--window", type=int, default=None,
                   help="fit window: N x N grid points, N odd >= 3 (default: the config's "
                        "strain.window_points, 9)")
    p.add_argument("--measure", choices=["small", "green-lagrange"], default=None)
    p.add_argument("--ingest", default=None, help="results/ingest/<test>.nc: mask DIC points "
                                                  "whose subset crosses the beam face edge")
    p.set_defaults(func=_run_strain)

    q = sub.add_parser("profiles", help="midspan profiles, neutral axis, curvature, thinning, "
                                        "virtual extensometers (+ figures)")
    q.add_argument("strain_nc", metavar="STRAIN.nc", help="results/strain/<test>.nc")
    q.add_argument("dic_nc", metavar="DIC.nc", help="results/dic/<test>.nc")
    q.add_argument("ingest_nc", metavar="INGEST.nc", help="results/ingest/<test>.nc")
    q.add_argument("out_nc", metavar="OUT.nc", help="output profiles netCDF")
    q.add_argument("--config", default=None, help=config_help("strain"))
    q.add_argument("--band-mm", type=float, default=None,
                   help="midspan band width [mm] (default: the config's strain.band_mm, 20)")
    q.add_argument("--figures-dir", default=None, help="write the strain-map/profile PNGs here")
    q.set_defaults(func=_run_profiles)
