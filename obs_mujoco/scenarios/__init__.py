"""One module per chapter registering its named scenarios (imported by the registry)."""
