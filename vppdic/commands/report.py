"""``vppdic report``: Table VI report from per-test result files."""
from __future__ import annotations

from vppdic.config import ReportConfig
from vppdic.io.config_file import config_help, config_section


def _run(args) -> int:
    from vppdic.stages.report import run_report

    cfg = config_section(args.config, "report")
    tests = args.tests
    out = args.out or f"{args.results}/report/table_vi.h5"
    figures = args.figures or f"{args.results}/figures"
    run_report([f"{args.results}/ingest/{t}.nc" for t in tests],
               [f"{args.results}/models/{t}.nc" for t in tests],
               [f"{args.results}/stiffness/{t}.nc" for t in tests],
               [f"{args.results}/profiles/{t}.nc" for t in tests],
               out, config=ReportConfig.from_mapping(cfg),
               figures_dir=figures, cards_dir=args.cards)
    print(out)
    return 0


def register(sub) -> None:
    p = sub.add_parser("report", help="Eq. 30 errors and Table VI (HDF5, CSV, Markdown, figures)")
    p.add_argument("tests", nargs="+", help="test ids (files under RESULTS/<stage>/<test>.nc)")
    p.add_argument("--results", default="results",
                   help="results folder the tests' files are read from (default: results)")
    p.add_argument("--out", default=None,
                   help="report HDF5 path; its tables and index.md go beside it (default: "
                        "RESULTS/report/table_vi.h5)")
    p.add_argument("--figures", default=None, help="figures folder (default: RESULTS/figures)")
    p.add_argument("--cards", default=None,
                   help="model parameter cards folder (default: the cards shipped in vppdic/cards)")
    p.add_argument("--config", default=None, help=config_help("report"))
    p.set_defaults(func=_run)
