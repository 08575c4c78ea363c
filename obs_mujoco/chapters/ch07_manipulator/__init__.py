"""Chapter package ch07_manipulator (see README.md beside this file)."""
