"""One module per ``vppdic`` subcommand; each defines ``register(subparsers)``."""
