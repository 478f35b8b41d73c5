"""vppdic.dic."""
