"""Standalone runner scripts, one per DIC peer, run with that peer's venv python (see
``vppdic.bench.peers``). They import only numpy and the peer, never vppdic."""
