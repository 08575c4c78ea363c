"""Chapter package ch08_spacecraft_attitude (see README.md beside this file)."""
