"""vppdic.bench."""
