"""Chapter package ch03_dg_graphical_games (see README.md beside this file)."""
