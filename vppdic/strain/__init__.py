"""vppdic.strain."""
