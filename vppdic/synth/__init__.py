"""vppdic.synth."""
