"""``vppdic stiffness INGEST_NC PROFILES_NC OUT_NC``: EI_i, EI_p of one test (stiffness stage)."""
from __future__ import annotations

from vppdic.config import StiffnessConfig
from vppdic.io.config_file import config_help, config_section


def _run(args) -> int:
    from vppdic.io.stage_files import open_stage_file
    from vppdic.stages.stiffness import run_stiffness

    section = config_section(args.config, "stiffness")
    if args.profiles_nc:  # the stage reads an absent file as "no DIC"; a named one must be there
        open_stage_file(args.profiles_nc, "profiles").close()
    print(run_stiffness(args.ingest_nc, args.profiles_nc or None, args.out_nc,
                        config=StiffnessConfig.from_mapping(section)))
    return 0


def register(sub) -> None:
    p = sub.add_parser("stiffness", help="EI_i and EI_p (Table II) of one test from its load log "
                                         "and DIC moment-curvature")
    p.add_argument("ingest_nc", help="results/ingest/<test>.nc")
    p.add_argument("profiles_nc", help="results/profiles/<test>.nc ('' = none: M-kappa EI NaN)")
    p.add_argument("out_nc", help="output, e.g. results/stiffness/<test>.nc")
    p.add_argument("--config", default=None, help=config_help("stiffness"))
    p.set_defaults(func=_run)
