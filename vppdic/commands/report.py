"""``vppdic report``: Table VI report from per-test result files."""
from __future__ import annotations

from vppdic.config import ReportConfig
from vppdic.io.config_file import config_help, config_section


def _run(args) -> int:
    from vppdic.stages.report import run_report

    cfg = config_section(args.config, "report")
    tests = args.tests
    run_report([f"{args.results}/ingest/{t}.nc" for t in tests],
               [f"{args.results}/models/{t}.nc" for t in tests],
               [f"{args.results}/stiffness/{t}.nc" for t in tests],
               [f"{args.results}/profiles/{t}.nc" for t in tests],
               args.out, config=ReportConfig.from_mapping(cfg),
               figures_dir=args.figures, cards_dir=args.cards)
    print(args.out)
    return 0


def register(sub) -> None:
    p = sub.add_parser("report", help="Eq. 30 errors and Table VI (HDF5, CSV, Markdown, figures)")
    p.add_argument("tests", nargs="+", help="test ids (files under RESULTS/<stage>/<test>.nc)")
    p.add_argument("--results", default="results", help="results folder")
    p.add_argument("--out", default="results/report/table_vi.h5", help="report HDF5 path")
    p.add_argument("--figures", default="results/figures", help="figures folder")
    p.add_argument("--cards", default=None,
                   help="model parameter cards folder (default: the cards shipped in vppdic/cards)")
    p.add_argument("--config", default=None, help=config_help("report"))
    p.set_defaults(func=_run)
