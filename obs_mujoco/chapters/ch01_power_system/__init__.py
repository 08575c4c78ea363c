"""Chapter 1: polynomial observer-based control (see README.md beside this file)."""
