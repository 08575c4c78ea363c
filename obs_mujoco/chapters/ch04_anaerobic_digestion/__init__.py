"""Chapter package ch04_anaerobic_digestion (see README.md beside this file)."""
