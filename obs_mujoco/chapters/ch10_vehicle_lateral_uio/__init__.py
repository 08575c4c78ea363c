"""Chapter package ch10_vehicle_lateral_uio (see README.md beside this file)."""
