"""vppdic.models."""
