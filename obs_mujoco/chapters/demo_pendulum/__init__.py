"""Chapter package demo_pendulum (see README.md beside this file)."""
