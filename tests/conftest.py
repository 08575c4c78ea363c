import os

os.environ.setdefault("MPLBACKEND", "Agg")
os.environ.setdefault("RERUN_ANALYTICS", "0")
