"""vppdic.report."""
