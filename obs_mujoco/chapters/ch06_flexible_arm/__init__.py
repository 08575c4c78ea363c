"""Chapter package ch06_flexible_arm (see README.md beside this file)."""
