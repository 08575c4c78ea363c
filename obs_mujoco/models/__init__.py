"""Book models of the chapters (formula dynamics, perturbations, MJCF generators)."""
