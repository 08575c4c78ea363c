"""Chapter package ch05_mobile_robot (see README.md beside this file)."""
