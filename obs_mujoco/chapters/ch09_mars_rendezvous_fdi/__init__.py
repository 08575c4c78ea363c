"""Chapter 9: thruster fault diagnosis of the Mars Sample Return chaser (see README.md beside this file)."""
