"""Chapter package ch02_wind_turbine (see README.md beside this file)."""
