"""``vppdic models INGEST_NC OUT_NC``: VPPB and JC-p curves of one test (models stage)."""
from __future__ import annotations

from vppdic.config import ModelsConfig
from vppdic.io.config_file import config_help, config_section


def _run(args) -> int:
    from vppdic.stages.models import run_models

    section = config_section(args.config, "models")
    print(run_models(args.ingest_nc, args.out_nc, config=ModelsConfig.from_mapping(section),
                     cards_dir=args.cards_dir))
    return 0


def register(sub) -> None:
    p = sub.add_parser("models", help="VPPB and JC-p load-displacement curves of one test")
    p.add_argument("ingest_nc", help="results/ingest/<test>.nc")
    p.add_argument("out_nc", help="output, e.g. results/models/<test>.nc")
    p.add_argument("--config", default=None, help=config_help("models"))
    p.add_argument("--cards-dir", default=None,
                   help="folder with vppb.yaml, beams.yaml and jcp.yaml (default: the cards "
                        "shipped in vppdic/cards)")
    p.set_defaults(func=_run)
